//! The virtual machine's state and primitives: reading the pickle's bytes, the stack with its
//! marks, the memo and the heap. What each opcode does is in `exec.rs`; it builds [`Value`]s and
//! imports and calls nothing.

use super::literals::{show, utf8};
use super::value::{Heap, Obj, Value};
use std::collections::HashMap;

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
}
