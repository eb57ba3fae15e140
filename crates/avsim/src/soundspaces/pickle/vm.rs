//! The virtual machine: runs the opcodes, builds [`Value`]s, imports and calls nothing.

use super::op;
use super::value::{Heap, Obj, Value};
use super::HIGHEST_PROTOCOL;
use std::borrow::Cow;
use std::collections::HashMap;
use std::rc::Rc;

/// The restricted unpickler: CPython's `pickle._Unpickler` with every import and call replaced by
/// an opaque [`Obj::Global`] / [`Obj::Object`].
pub(super) struct Unpickler<'a> {
    pub(super) data: &'a [u8],
    pub(super) pos: usize,
    /// Offset and name of the opcode being run, for error messages.
    pub(super) op_start: usize,
    pub(super) op_name: &'static str,
    pub(super) stack: Vec<Value>,
    /// Stack lengths at each open `MARK`. As in CPython, values below the top mark cannot be popped
    /// until it is closed.
    pub(super) marks: Vec<usize>,
    /// Keyed by the pickle's index (a map, not a vector, so a huge `LONG_BINPUT` index costs
    /// nothing).
    pub(super) memo: HashMap<u64, Value>,
    pub(super) heap: Heap,
}

pub(super) type VmResult<T> = std::result::Result<T, String>;

impl<'a> Unpickler<'a> {
    pub(super) fn new(data: &'a [u8]) -> Self {
        Unpickler {
            data,
            pos: 0,
            op_start: 0,
            op_name: "",
            stack: Vec::new(),
            marks: Vec::new(),
            memo: HashMap::new(),
            heap: Heap::default(),
        }
    }

    pub(super) fn error(&self, message: impl std::fmt::Display) -> String {
        format!("byte {}: {}: {message}", self.op_start, self.op_name)
    }

    pub(super) fn truncated(&self) -> String {
        format!("truncated at byte {} in {} (opcode at byte {})", self.data.len(), self.op_name, self.op_start)
    }

    pub(super) fn take(&mut self, len: usize) -> VmResult<&'a [u8]> {
        let data = self.data;
        if len > data.len() - self.pos {
            return Err(self.truncated());
        }
        let bytes = &data[self.pos..self.pos + len];
        self.pos += len;
        Ok(bytes)
    }

    pub(super) fn array<const N: usize>(&mut self) -> VmResult<[u8; N]> {
        let bytes = self.take(N)?;
        let mut out = [0; N];
        out.copy_from_slice(bytes);
        Ok(out)
    }

    pub(super) fn u8(&mut self) -> VmResult<u8> {
        Ok(self.array::<1>()?[0])
    }

    pub(super) fn u32(&mut self) -> VmResult<u32> {
        Ok(u32::from_le_bytes(self.array()?))
    }

    pub(super) fn i32(&mut self) -> VmResult<i32> {
        Ok(i32::from_le_bytes(self.array()?))
    }

    pub(super) fn u64(&mut self) -> VmResult<u64> {
        Ok(u64::from_le_bytes(self.array()?))
    }

    /// Bytes of a length read from the pickle, refused before allocating if longer than the rest.
    pub(super) fn counted(&mut self, len: u64) -> VmResult<&'a [u8]> {
        let len = usize::try_from(len).map_err(|_| self.truncated())?;
        self.take(len)
    }

    /// A signed 32-bit length (`BINSTRING`, `LONG4`); CPython refuses a negative one.
    pub(super) fn signed_len(&mut self) -> VmResult<u64> {
        let len = self.i32()?;
        u64::try_from(len).map_err(|_| self.error(format!("negative length {len}")))
    }

    /// The text-protocol argument up to the next newline (not included).
    pub(super) fn line(&mut self) -> VmResult<&'a [u8]> {
        let data = self.data;
        let rest = &data[self.pos..];
        let Some(end) = rest.iter().position(|&b| b == b'\n') else {
            return Err(self.truncated());
        };
        self.pos += end + 1;
        Ok(&rest[..end])
    }

    /// A decimal line (`INT`, `LONG`, `PUT`, `GET`), trimmed as Python's `int()` does.
    pub(super) fn decimal_line(&mut self) -> VmResult<&'a str> {
        let line = self.line()?;
        std::str::from_utf8(line)
            .map(str::trim)
            .map_err(|_| self.error(format!("not a decimal number: {}", show(line))))
    }

    pub(super) fn push(&mut self, value: Value) {
        self.stack.push(value);
    }

    pub(super) fn alloc(&mut self, obj: Obj) {
        let value = self.heap.alloc(obj);
        self.push(value);
    }

    /// The stack length below which the current mark hides values.
    pub(super) fn floor(&self) -> usize {
        self.marks.last().copied().unwrap_or(0)
    }

    pub(super) fn pop(&mut self) -> VmResult<Value> {
        if self.stack.len() <= self.floor() {
            return Err(self.error("stack underflow"));
        }
        self.stack.pop().ok_or_else(|| self.error("stack underflow"))
    }

    pub(super) fn top(&self) -> VmResult<Value> {
        if self.stack.len() <= self.floor() {
            return Err(self.error("stack underflow"));
        }
        self.stack.last().copied().ok_or_else(|| self.error("stack underflow"))
    }

    /// The values pushed since the last `MARK`, which is closed.
    pub(super) fn pop_mark(&mut self) -> VmResult<Vec<Value>> {
        let Some(mark) = self.marks.pop() else {
            return Err(self.error("no MARK to close"));
        };
        // Every mark is at most the stack length when it is pushed, and pops never go below it.
        Ok(self.stack.split_off(mark.min(self.stack.len())))
    }

    pub(super) fn pop_n<const N: usize>(&mut self) -> VmResult<[Value; N]> {
        let mut out = [Value::None; N];
        for slot in out.iter_mut().rev() {
            *slot = self.pop()?;
        }
        Ok(out)
    }

    pub(super) fn pairs(&self, items: Vec<Value>) -> VmResult<Vec<(Value, Value)>> {
        if items.len() % 2 != 0 {
            return Err(self.error(format!("{} values since MARK, not key-value pairs", items.len())));
        }
        Ok(items.chunks_exact(2).map(|pair| (pair[0], pair[1])).collect())
    }

    pub(super) fn extend_list(&mut self, items: Vec<Value>) -> VmResult<()> {
        let target = self.top()?;
        match self.heap.get_mut(target) {
            Some(Obj::List(list)) => {
                list.extend(items);
                Ok(())
            }
            _ => Err(self.error(format!("the target is {}, not a list", self.heap.describe(target)))),
        }
    }

    pub(super) fn extend_dict(&mut self, pairs: Vec<(Value, Value)>) -> VmResult<()> {
        let target = self.top()?;
        match self.heap.get_mut(target) {
            Some(Obj::Dict(dict)) => {
                dict.extend(pairs);
                Ok(())
            }
            _ => Err(self.error(format!("the target is {}, not a dict", self.heap.describe(target)))),
        }
    }

    pub(super) fn memo_put(&mut self, index: u64) -> VmResult<()> {
        let value = self.top()?;
        self.memo.insert(index, value);
        Ok(())
    }

    pub(super) fn memo_get(&mut self, index: u64) -> VmResult<()> {
        let value = *self.memo.get(&index).ok_or_else(|| self.error(format!("memo entry {index} is not defined")))?;
        self.push(value);
        Ok(())
    }

    pub(super) fn global(&mut self, module: &[u8], name: &[u8]) {
        let (module, name) = (utf8(module), utf8(name));
        self.alloc(Obj::Global { module, name });
    }

    /// Runs the pickle to its `STOP`: the heap and the top value.
    pub(super) fn run(mut self) -> VmResult<(Heap, Value)> {
        loop {
            self.op_start = self.pos;
            self.op_name = "";
            let Some(&code) = self.data.get(self.pos) else {
                return Err(format!("truncated at byte {}: the pickle ends without a STOP opcode", self.data.len()));
            };
            self.pos += 1;
            let Some(name) = op::name(code) else {
                return Err(format!("byte {}: unknown opcode 0x{code:02x}", self.op_start));
            };
            self.op_name = name;
            if code == op::STOP {
                let top = self.pop()?;
                return Ok((self.heap, top));
            }
            self.step(code)?;
        }
    }

    /// Runs one opcode (after its code byte).
    pub(super) fn step(&mut self, code: u8) -> VmResult<()> {
        match code {
            op::PROTO => {
                let version = self.u8()?;
                if version > HIGHEST_PROTOCOL {
                    return Err(self.error(format!("unsupported pickle protocol {version}")));
                }
            }
            op::FRAME => {
                // Frames only group opcodes for buffered reading; a frame must fit in the data.
                let len = self.u64()?;
                let remaining = self.data.len() - self.pos;
                if !usize::try_from(len).is_ok_and(|len| len <= remaining) {
                    return Err(self.truncated());
                }
            }
            op::MARK => self.marks.push(self.stack.len()),
            op::POP => {
                // CPython: POP on an empty (marked) stack discards the mark instead.
                if self.stack.len() > self.floor() {
                    self.pop()?;
                } else {
                    self.pop_mark()?;
                }
            }
            op::POP_MARK => {
                self.pop_mark()?;
            }
            op::DUP => {
                let value = self.top()?;
                self.push(value);
            }

            op::NONE => self.push(Value::None),
            op::NEWTRUE => self.push(Value::Bool(true)),
            op::NEWFALSE => self.push(Value::Bool(false)),
            op::INT => {
                let text = self.decimal_line()?;
                // Protocol 0 writes bools as INT "01" / "00".
                let value = match text {
                    "01" => Value::Bool(true),
                    "00" => Value::Bool(false),
                    _ => Value::Int(self.parse_int(text)?),
                };
                self.push(value);
            }
            op::BININT => {
                let value = self.i32()?;
                self.push(Value::Int(value.into()));
            }
            op::BININT1 => {
                let value = self.u8()?;
                self.push(Value::Int(value.into()));
            }
            op::BININT2 => {
                let value = u16::from_le_bytes(self.array()?);
                self.push(Value::Int(value.into()));
            }
            op::LONG => {
                let text = self.decimal_line()?;
                let text = text.strip_suffix('L').unwrap_or(text);
                let value = self.parse_int(text)?;
                self.push(Value::Int(value));
            }
            op::LONG1 => {
                let len = self.u8()?;
                let bytes = self.counted(len.into())?;
                let value = self.decode_long(bytes)?;
                self.push(Value::Int(value));
            }
            op::LONG4 => {
                let len = self.signed_len()?;
                let bytes = self.counted(len)?;
                let value = self.decode_long(bytes)?;
                self.push(Value::Int(value));
            }
            op::FLOAT => {
                let text = self.decimal_line()?;
                let value = text.parse::<f64>().map_err(|_| self.error(format!("not a float: {}", show(text))))?;
                self.push(Value::Float(value));
            }
            op::BINFLOAT => {
                let value = f64::from_be_bytes(self.array()?);
                self.push(Value::Float(value));
            }

            op::STRING => {
                let line = self.line()?;
                let bytes = self.python_string_literal(line)?;
                self.alloc(Obj::Bytes(bytes));
            }
            op::BINSTRING => {
                let len = self.signed_len()?;
                let bytes = self.counted(len)?.to_vec();
                self.alloc(Obj::Bytes(bytes));
            }
            op::SHORT_BINSTRING | op::SHORT_BINBYTES => {
                let len = self.u8()?;
                let bytes = self.counted(len.into())?.to_vec();
                self.alloc(Obj::Bytes(bytes));
            }
            op::BINBYTES => {
                let len = self.u32()?;
                let bytes = self.counted(len.into())?.to_vec();
                self.alloc(Obj::Bytes(bytes));
            }
            op::BINBYTES8 | op::BYTEARRAY8 => {
                let len = self.u64()?;
                let bytes = self.counted(len)?.to_vec();
                self.alloc(Obj::Bytes(bytes));
            }
            op::UNICODE => {
                let line = self.line()?;
                let text = self.raw_unicode_escape(line)?;
                self.alloc(Obj::Str(text.into()));
            }
            op::BINUNICODE => {
                let len = self.u32()?;
                let bytes = self.counted(len.into())?;
                self.alloc(Obj::Str(utf8(bytes)));
            }
            op::SHORT_BINUNICODE => {
                let len = self.u8()?;
                let bytes = self.counted(len.into())?;
                self.alloc(Obj::Str(utf8(bytes)));
            }
            op::BINUNICODE8 => {
                let len = self.u64()?;
                let bytes = self.counted(len)?;
                self.alloc(Obj::Str(utf8(bytes)));
            }

            op::EMPTY_LIST => self.alloc(Obj::List(Vec::new())),
            op::EMPTY_TUPLE => self.alloc(Obj::Tuple(Vec::new())),
            op::EMPTY_DICT => self.alloc(Obj::Dict(Vec::new())),
            op::EMPTY_SET => self.alloc(Obj::Set(Vec::new())),
            op::LIST => {
                let items = self.pop_mark()?;
                self.alloc(Obj::List(items));
            }
            op::TUPLE => {
                let items = self.pop_mark()?;
                self.alloc(Obj::Tuple(items));
            }
            op::TUPLE1 => {
                let items = self.pop_n::<1>()?;
                self.alloc(Obj::Tuple(items.to_vec()));
            }
            op::TUPLE2 => {
                let items = self.pop_n::<2>()?;
                self.alloc(Obj::Tuple(items.to_vec()));
            }
            op::TUPLE3 => {
                let items = self.pop_n::<3>()?;
                self.alloc(Obj::Tuple(items.to_vec()));
            }
            op::DICT => {
                let items = self.pop_mark()?;
                let pairs = self.pairs(items)?;
                self.alloc(Obj::Dict(pairs));
            }
            op::FROZENSET => {
                let items = self.pop_mark()?;
                self.alloc(Obj::Set(items));
            }
            op::APPEND => {
                let value = self.pop()?;
                self.extend_list(vec![value])?;
            }
            op::APPENDS => {
                let items = self.pop_mark()?;
                self.extend_list(items)?;
            }
            op::SETITEM => {
                let [key, value] = self.pop_n::<2>()?;
                self.extend_dict(vec![(key, value)])?;
            }
            op::SETITEMS => {
                let items = self.pop_mark()?;
                let pairs = self.pairs(items)?;
                self.extend_dict(pairs)?;
            }
            op::ADDITEMS => {
                let items = self.pop_mark()?;
                let target = self.top()?;
                match self.heap.get_mut(target) {
                    Some(Obj::Set(set)) => set.extend(items),
                    _ => return Err(self.error(format!("the target is {}, not a set", self.heap.describe(target)))),
                }
            }

            op::GLOBAL => {
                let module = self.line()?;
                let name = self.line()?;
                self.global(module, name);
            }
            op::STACK_GLOBAL => {
                let [module, name] = self.pop_n::<2>()?;
                let (Some(Obj::Str(module)), Some(Obj::Str(name))) = (self.heap.get(module), self.heap.get(name))
                else {
                    return Err(self.error("the module and name are not both str"));
                };
                let (module, name) = (Rc::clone(module), Rc::clone(name));
                self.alloc(Obj::Global { module, name });
            }
            op::REDUCE | op::NEWOBJ => {
                let [callable, args] = self.pop_n::<2>()?;
                self.alloc(Obj::Object { callable, args, state: None });
            }
            op::NEWOBJ_EX => {
                // The keyword arguments only matter to a real constructor.
                let [callable, args, _kwargs] = self.pop_n::<3>()?;
                self.alloc(Obj::Object { callable, args, state: None });
            }
            op::INST => {
                let module = self.line()?;
                let name = self.line()?;
                let args = self.pop_mark()?;
                self.global(module, name);
                let callable = self.pop()?;
                let args = self.heap.alloc(Obj::Tuple(args));
                self.alloc(Obj::Object { callable, args, state: None });
            }
            op::OBJ => {
                let mut items = self.pop_mark()?;
                if items.is_empty() {
                    return Err(self.error("no class after MARK"));
                }
                let callable = items.remove(0);
                let args = self.heap.alloc(Obj::Tuple(items));
                self.alloc(Obj::Object { callable, args, state: None });
            }
            op::BUILD => {
                let new_state = self.pop()?;
                let target = self.top()?;
                match self.heap.get_mut(target) {
                    Some(Obj::Object { state, .. }) => *state = Some(new_state),
                    _ => return Err(self.error(format!("the target is {}, not an object", self.heap.describe(target)))),
                }
            }

            op::PUT => {
                let text = self.decimal_line()?;
                let index = text.parse::<u64>().map_err(|_| self.error(format!("bad memo index {}", show(text))))?;
                self.memo_put(index)?;
            }
            op::BINPUT => {
                let index = self.u8()?;
                self.memo_put(index.into())?;
            }
            op::LONG_BINPUT => {
                let index = self.u32()?;
                self.memo_put(index.into())?;
            }
            op::MEMOIZE => {
                let index = self.memo.len() as u64;
                self.memo_put(index)?;
            }
            op::GET => {
                let text = self.decimal_line()?;
                let index = text.parse::<u64>().map_err(|_| self.error(format!("bad memo index {}", show(text))))?;
                self.memo_get(index)?;
            }
            op::BINGET => {
                let index = self.u8()?;
                self.memo_get(index.into())?;
            }
            op::LONG_BINGET => {
                let index = self.u32()?;
                self.memo_get(index.into())?;
            }

            op::PERSID | op::BINPERSID => return Err(self.error("persistent ids are not supported")),
            op::EXT1 | op::EXT2 | op::EXT4 => return Err(self.error("the extension registry is not supported")),
            op::NEXT_BUFFER | op::READONLY_BUFFER => {
                return Err(self.error("out-of-band buffers are not supported"));
            }
            _ => return Err(format!("byte {}: unknown opcode 0x{code:02x}", self.op_start)),
        }
        Ok(())
    }

    pub(super) fn parse_int(&self, text: &str) -> VmResult<i64> {
        text.parse::<i64>().map_err(|e| match e.kind() {
            std::num::IntErrorKind::PosOverflow | std::num::IntErrorKind::NegOverflow => {
                self.error(format!("integer {} does not fit in 64 bits", show(text)))
            }
            _ => self.error(format!("not an integer: {}", show(text))),
        })
    }

    /// A little-endian two's-complement integer (`LONG1`, `LONG4`), which must fit in 64 bits.
    pub(super) fn decode_long(&self, bytes: &[u8]) -> VmResult<i64> {
        let Some(&last) = bytes.last() else { return Ok(0) };
        let fill = if last & 0x80 != 0 { 0xff } else { 0 };
        let mut le = [fill; 8];
        let (low, high) = bytes.split_at(bytes.len().min(8));
        le[..low.len()].copy_from_slice(low);
        let value = i64::from_le_bytes(le);
        // The bytes above the 8th must be the sign extension of the 64-bit value.
        let sign = if value < 0 { 0xff } else { 0 };
        if high.iter().any(|&b| b != sign) {
            return Err(self.error(format!("a {}-byte integer does not fit in 64 bits", bytes.len())));
        }
        Ok(value)
    }

    /// A protocol-0 `STRING` argument: a Python `repr` of bytes, quoted, with backslash escapes.
    pub(super) fn python_string_literal(&self, line: &[u8]) -> VmResult<Vec<u8>> {
        let body = match line {
            [q, body @ .., last] if (*q == b'\'' || *q == b'"') && last == q => body,
            _ => return Err(self.error(format!("not a quoted string: {}", show(line)))),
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
                return Err(self.error("string ends in a lone backslash"));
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
                        return Err(self.error("invalid \\x escape in a string"));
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
    pub(super) fn raw_unicode_escape(&self, line: &[u8]) -> VmResult<String> {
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
                return Err(self.error("truncated \\uXXXX escape in a string"));
            };
            // A lone surrogate (which Python allows in a str) becomes U+FFFD.
            out.push(char::from_u32(value).unwrap_or(char::REPLACEMENT_CHARACTER));
            i += 1 + digits;
        }
        Ok(out)
    }
}

/// The value of ASCII hex digits (at most 8 of them).
pub(super) fn hex_value(digits: &[u8]) -> Option<u32> {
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

/// A name from the pickle for an error message, cut short.
pub(super) fn cut(text: &str) -> Cow<'_, str> {
    const MAX: usize = 60;
    match text.char_indices().nth(MAX) {
        Some((end, _)) => format!("{}…", &text[..end]).into(),
        None => text.into(),
    }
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
