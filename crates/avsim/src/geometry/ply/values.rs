//! Scalar values of a PLY body, binary (either endianness) or ASCII.

use super::header::Scalar;

/// A stream of scalar values of the body.
pub(super) trait Values {
    /// The next value, read as `ty`.
    fn next(&mut self, ty: Scalar) -> std::result::Result<f64, String>;
    /// Bytes not read yet.
    fn remaining(&self) -> usize;
    /// Where the reader is, for messages.
    fn location(&self) -> String;
}

pub(super) struct BinaryValues<'a> {
    pub(super) data: &'a [u8],
    pub(super) pos: usize,
    pub(super) big_endian: bool,
}

impl BinaryValues<'_> {
    pub(super) fn take<const N: usize>(&mut self) -> std::result::Result<[u8; N], String> {
        let bytes = self
            .data
            .get(self.pos..self.pos.saturating_add(N))
            .and_then(|b| <[u8; N]>::try_from(b).ok())
            .ok_or_else(|| format!("unexpected end of data at body byte {}", self.pos))?;
        self.pos += N;
        Ok(bytes)
    }
}

macro_rules! read_binary {
    ($self:ident, $t:ty) => {{
        let b = $self.take::<{ std::mem::size_of::<$t>() }>()?;
        (if $self.big_endian { <$t>::from_be_bytes(b) } else { <$t>::from_le_bytes(b) }) as f64
    }};
}

impl Values for BinaryValues<'_> {
    fn next(&mut self, ty: Scalar) -> std::result::Result<f64, String> {
        Ok(match ty {
            Scalar::I8 => read_binary!(self, i8),
            Scalar::U8 => read_binary!(self, u8),
            Scalar::I16 => read_binary!(self, i16),
            Scalar::U16 => read_binary!(self, u16),
            Scalar::I32 => read_binary!(self, i32),
            Scalar::U32 => read_binary!(self, u32),
            Scalar::F32 => read_binary!(self, f32),
            Scalar::F64 => read_binary!(self, f64),
        })
    }

    fn remaining(&self) -> usize {
        self.data.len().saturating_sub(self.pos)
    }

    fn location(&self) -> String {
        format!("body byte {}", self.pos)
    }
}

pub(super) struct AsciiValues<'a> {
    pub(super) data: &'a [u8],
    pub(super) pos: usize,
    pub(super) line: usize,
}

impl Values for AsciiValues<'_> {
    fn next(&mut self, ty: Scalar) -> std::result::Result<f64, String> {
        while let Some(&b) = self.data.get(self.pos) {
            if !b.is_ascii_whitespace() {
                break;
            }
            self.line += usize::from(b == b'\n');
            self.pos += 1;
        }
        let start = self.pos;
        while self.data.get(self.pos).is_some_and(|b| !b.is_ascii_whitespace()) {
            self.pos += 1;
        }
        let token = self.data.get(start..self.pos).unwrap_or(&[]);
        if token.is_empty() {
            return Err(format!("unexpected end of data after body line {}", self.line));
        }
        let text = std::str::from_utf8(token).unwrap_or("<binary>");
        let value: f64 = text.parse().map_err(|_| format!("body line {}: '{text}' is not a number", self.line))?;
        let integer = !matches!(ty, Scalar::F32 | Scalar::F64);
        if integer && value.fract() != 0.0 {
            return Err(format!("body line {}: '{text}' is not an integer", self.line));
        }
        Ok(value)
    }

    fn remaining(&self) -> usize {
        self.data.len().saturating_sub(self.pos)
    }

    fn location(&self) -> String {
        format!("body line {}", self.line)
    }
}
