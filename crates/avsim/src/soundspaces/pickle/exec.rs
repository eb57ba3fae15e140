//! Running a pickle: the loop to `STOP` and what each opcode does to the stack, the memo and the
//! heap. Globals and calls only build opaque [`Obj`]s; nothing is imported or called.

use super::literals::{decode_long, parse_int, python_string_literal, raw_unicode_escape, show, utf8};
use super::op::{self, HIGHEST_PROTOCOL};
use super::value::{Heap, Obj, Value};
use super::vm::{Unpickler, VmResult};
use std::rc::Rc;

impl Unpickler<'_> {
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
    fn step(&mut self, code: u8) -> VmResult<()> {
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
                    _ => Value::Int(parse_int(text).map_err(|e| self.error(e))?),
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
                let value = parse_int(text).map_err(|e| self.error(e))?;
                self.push(Value::Int(value));
            }
            op::LONG1 => {
                let len = self.u8()?;
                let bytes = self.counted(len.into())?;
                let value = decode_long(bytes).map_err(|e| self.error(e))?;
                self.push(Value::Int(value));
            }
            op::LONG4 => {
                let len = self.signed_len()?;
                let bytes = self.counted(len)?;
                let value = decode_long(bytes).map_err(|e| self.error(e))?;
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
                let bytes = python_string_literal(line).map_err(|e| self.error(e))?;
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
                let text = raw_unicode_escape(line).map_err(|e| self.error(e))?;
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
}
