//! The literals of the text protocol (protocol 0 writes numbers and strings as Python source) and
//! the decoding of raw bytes, as free functions: each returns a bare message that the VM prefixes
//! with the opcode's offset and name (`Unpickler::error`).

use std::rc::Rc;

/// A decimal integer (`INT`, `LONG`), which must fit in 64 bits.
pub(super) fn parse_int(text: &str) -> Result<i64, String> {
    text.parse::<i64>().map_err(|e| match e.kind() {
        std::num::IntErrorKind::PosOverflow | std::num::IntErrorKind::NegOverflow => {
            format!("integer {} does not fit in 64 bits", show(text))
        }
        _ => format!("not an integer: {}", show(text)),
    })
}

/// A little-endian two's-complement integer (`LONG1`, `LONG4`), which must fit in 64 bits.
pub(super) fn decode_long(bytes: &[u8]) -> Result<i64, String> {
    let Some(&last) = bytes.last() else { return Ok(0) };
    let fill = if last & 0x80 != 0 { 0xff } else { 0 };
    let mut le = [fill; 8];
    let (low, high) = bytes.split_at(bytes.len().min(8));
    le[..low.len()].copy_from_slice(low);
    let value = i64::from_le_bytes(le);
    // The bytes above the 8th must be the sign extension of the 64-bit value.
    let sign = if value < 0 { 0xff } else { 0 };
    if high.iter().any(|&b| b != sign) {
        return Err(format!("a {}-byte integer does not fit in 64 bits", bytes.len()));
    }
    Ok(value)
}

/// A protocol-0 `STRING` argument: a Python `repr` of bytes, quoted, with backslash escapes.
pub(super) fn python_string_literal(line: &[u8]) -> Result<Vec<u8>, String> {
    let body = match line {
        [q, body @ .., last] if (*q == b'\'' || *q == b'"') && last == q => body,
        _ => return Err(format!("not a quoted string: {}", show(line))),
    };
    let mut out = Vec::with_capacity(body.len());
    let mut i = 0;
    while let Some(&b) = body.get(i) {
        i += 1;
        if b != b'\\' {
            out.push(b);
            continue;
        }
        let Some(&e) = body.get(i) else {
            return Err("string ends in a lone backslash".to_string());
        };
        i += 1;
        match e {
            b'\n' => {}
            b'\\' | b'\'' | b'"' => out.push(e),
            b'a' => out.push(7),
            b'b' => out.push(8),
            b'f' => out.push(12),
            b'n' => out.push(b'\n'),
            b'r' => out.push(b'\r'),
            b't' => out.push(b'\t'),
            b'v' => out.push(11),
            b'x' => {
                let value = body.get(i..i + 2).and_then(hex_value);
                let Some(value) = value else {
                    return Err("invalid \\x escape in a string".to_string());
                };
                // Two hex digits are at most 0xff.
                out.push(value as u8);
                i += 2;
            }
            b'0'..=b'7' => {
                // Up to three octal digits; Python keeps the low 8 bits.
                let mut value = u32::from(e - b'0');
                for _ in 0..2 {
                    match body.get(i) {
                        Some(&d @ b'0'..=b'7') => {
                            value = value * 8 + u32::from(d - b'0');
                            i += 1;
                        }
                        _ => break,
                    }
                }
                out.push((value & 0xff) as u8);
            }
            // An unknown escape stays as written, as in Python.
            _ => out.extend_from_slice(&[b'\\', e]),
        }
    }
    Ok(out)
}

/// A protocol-0 `UNICODE` argument, in Python's `raw-unicode-escape`: bytes are Latin-1 code
/// points, except `\uXXXX` and `\UXXXXXXXX` after an odd number of backslashes.
pub(super) fn raw_unicode_escape(line: &[u8]) -> Result<String, String> {
    let mut out = String::with_capacity(line.len());
    let mut i = 0;
    while let Some(&b) = line.get(i) {
        if b != b'\\' {
            out.push(char::from(b));
            i += 1;
            continue;
        }
        let run = line[i..].iter().take_while(|&&c| c == b'\\').count();
        i += run;
        let digits = match line.get(i) {
            Some(b'u') if run % 2 == 1 => 4,
            Some(b'U') if run % 2 == 1 => 8,
            _ => {
                out.extend(std::iter::repeat_n('\\', run));
                continue;
            }
        };
        out.extend(std::iter::repeat_n('\\', run - 1));
        let value = line.get(i + 1..i + 1 + digits).and_then(hex_value);
        let Some(value) = value else {
            return Err("truncated \\uXXXX escape in a string".to_string());
        };
        // A lone surrogate (which Python allows in a str) becomes U+FFFD.
        out.push(char::from_u32(value).unwrap_or(char::REPLACEMENT_CHARACTER));
        i += 1 + digits;
    }
    Ok(out)
}

/// The value of ASCII hex digits (at most 8 of them).
fn hex_value(digits: &[u8]) -> Option<u32> {
    let text = std::str::from_utf8(digits).ok()?;
    if text.is_empty() || !text.bytes().all(|b| b.is_ascii_hexdigit()) {
        return None;
    }
    u32::from_str_radix(text, 16).ok()
}

/// Pickled UTF-8; invalid sequences (CPython writes lone surrogates with `surrogatepass`) become
/// U+FFFD rather than an error, as no name this reader looks for contains one.
pub(super) fn utf8(bytes: &[u8]) -> Rc<str> {
    String::from_utf8_lossy(bytes).into()
}

/// Bytes of the pickle for an error message, escaped and cut short.
pub(super) fn show(bytes: impl AsRef<[u8]>) -> String {
    const MAX: usize = 40;
    let bytes = bytes.as_ref();
    let mut text: String =
        bytes.iter().take(MAX).flat_map(|&b| std::ascii::escape_default(b)).map(char::from).collect();
    if bytes.len() > MAX {
        text.push('…');
    }
    format!("'{text}'")
}
