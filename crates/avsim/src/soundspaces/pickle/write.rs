//! The protocol-2 writer.

use super::op;

/// Appends protocol-2 opcodes.
pub(super) struct Writer {
    pub(super) out: Vec<u8>,
    /// The next memo index; once the 32-bit indices run out, nothing more is memoized (shared).
    pub(super) next_memo: u32,
}

impl Writer {
    pub(super) fn int(&mut self, value: i64) {
        if let Ok(small) = u8::try_from(value) {
            self.out.extend_from_slice(&[op::BININT1, small]);
        } else if let Ok(medium) = u16::try_from(value) {
            self.out.push(op::BININT2);
            self.out.extend_from_slice(&medium.to_le_bytes());
        } else if let Ok(large) = i32::try_from(value) {
            self.out.push(op::BININT);
            self.out.extend_from_slice(&large.to_le_bytes());
        } else {
            self.out.extend_from_slice(&[op::LONG1, 8]);
            self.out.extend_from_slice(&value.to_le_bytes());
        }
    }

    pub(super) fn str(&mut self, text: &str) {
        self.out.push(op::BINUNICODE);
        // The strings written here are short constants.
        self.out.extend_from_slice(&(text.len() as u32).to_le_bytes());
        self.out.extend_from_slice(text.as_bytes());
    }

    /// Memoizes the top of the stack: its index, or `None` when the indices ran out.
    pub(super) fn put(&mut self) -> Option<u32> {
        let index = self.next_memo;
        self.next_memo = index.checked_add(1)?;
        if let Ok(short) = u8::try_from(index) {
            self.out.extend_from_slice(&[op::BINPUT, short]);
        } else {
            self.out.push(op::LONG_BINPUT);
            self.out.extend_from_slice(&index.to_le_bytes());
        }
        Some(index)
    }

    pub(super) fn get(&mut self, index: u32) {
        if let Ok(short) = u8::try_from(index) {
            self.out.extend_from_slice(&[op::BINGET, short]);
        } else {
            self.out.push(op::LONG_BINGET);
            self.out.extend_from_slice(&index.to_le_bytes());
        }
    }
}
