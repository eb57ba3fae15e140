//! The unpickler's values: plain data and opaque calls, containers in a [`Heap`].

use std::borrow::Cow;
use std::rc::Rc;

/// A value on the unpickler's stack. Containers live in the [`Heap`] and are referred to by index,
/// so a container reached twice (through the memo, as networkx's `_adj` shares each edge-data
/// dict between both directions) is one container, and a later mutation (`SETITEMS`, `BUILD`) is
/// seen through every reference. Indices also make reference cycles harmless: the heap is freed
/// at once, nothing is reference-counted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Value {
    None,
    Bool(bool),
    Int(i64),
    Float(f64),
    Ref(usize),
}

/// What a [`Value::Ref`] points to.
#[derive(Debug)]
pub(super) enum Obj {
    /// Shared, so `STACK_GLOBAL` on memoized strings copies nothing.
    Str(Rc<str>),
    /// `bytes`, `bytearray`, and Python 2 `str` (`STRING`, `BINSTRING`): raw bytes.
    Bytes(Vec<u8>),
    List(Vec<Value>),
    Tuple(Vec<Value>),
    /// Insertion-ordered pairs, as Python appended them; a repeated key is resolved by the reader
    /// of the dict (the last value wins, as in Python).
    Dict(Vec<(Value, Value)>),
    /// `set` or `frozenset`.
    Set(Vec<Value>),
    /// A class or function, by name; never imported.
    Global {
        module: Rc<str>,
        name: Rc<str>,
    },
    /// The result of calling `callable` with `args` (`REDUCE`, `NEWOBJ`, `INST`, `OBJ`), never
    /// actually called, with the state a `BUILD` gave it.
    Object {
        callable: Value,
        args: Value,
        state: Option<Value>,
    },
}

/// Every container the pickle built, indexed by [`Value::Ref`].
#[derive(Debug, Default)]
pub(super) struct Heap {
    pub(super) objs: Vec<Obj>,
}

impl Heap {
    pub(super) fn alloc(&mut self, obj: Obj) -> Value {
        self.objs.push(obj);
        Value::Ref(self.objs.len() - 1)
    }

    pub(super) fn get(&self, value: Value) -> Option<&Obj> {
        match value {
            Value::Ref(index) => self.objs.get(index),
            _ => None,
        }
    }

    pub(super) fn get_mut(&mut self, value: Value) -> Option<&mut Obj> {
        match value {
            Value::Ref(index) => self.objs.get_mut(index),
            _ => None,
        }
    }

    /// The bytes of a `str` (UTF-8) or of a Python 2 `str`, which Python 3 decodes to the same
    /// text when it is ASCII, as every name this reader compares is. O(1): nothing is validated, so
    /// a long string shared through the memo costs nothing per use.
    pub(super) fn text(&self, value: Value) -> Option<&[u8]> {
        match self.get(value)? {
            Obj::Str(s) => Some(s.as_bytes()),
            Obj::Bytes(b) => Some(b),
            _ => None,
        }
    }

    /// The items of a tuple or list.
    pub(super) fn items(&self, value: Value) -> Option<&[Value]> {
        match self.get(value)? {
            Obj::Tuple(items) | Obj::List(items) => Some(items),
            _ => None,
        }
    }

    pub(super) fn tuple(&self, value: Value) -> Option<&[Value]> {
        match self.get(value)? {
            Obj::Tuple(items) => Some(items),
            _ => None,
        }
    }

    pub(super) fn dict(&self, value: Value) -> Option<&[(Value, Value)]> {
        match self.get(value)? {
            Obj::Dict(pairs) => Some(pairs),
            _ => None,
        }
    }

    pub(super) fn global(&self, value: Value) -> Option<(&str, &str)> {
        match self.get(value)? {
            Obj::Global { module, name } => Some((&**module, &**name)),
            _ => None,
        }
    }

    /// The value of the string key `key` in `dict` (the last one, if repeated).
    pub(super) fn lookup(&self, dict: &[(Value, Value)], key: &str) -> Option<Value> {
        dict.iter().rev().find(|(k, _)| self.text(*k) == Some(key.as_bytes())).map(|(_, v)| *v)
    }

    /// An object whose callable is one of the globals `(module, name)` in `callables`: its
    /// arguments and state.
    pub(super) fn call_of(&self, value: Value, callables: &[(&str, &str)]) -> Option<(Value, Option<Value>)> {
        match self.get(value)? {
            Obj::Object { callable, args, state } => {
                let global = self.global(*callable)?;
                callables.contains(&global).then_some((*args, *state))
            }
            _ => None,
        }
    }

    /// A short description of a value for error messages ("a dict", "an object made by os.system").
    /// Not recursive, so it is cheap and bounded on any input.
    pub(super) fn describe(&self, value: Value) -> String {
        let obj = match value {
            Value::None => return "None".into(),
            Value::Bool(_) => return "a bool".into(),
            Value::Int(i) => return format!("the int {i}"),
            Value::Float(f) => return format!("the float {f}"),
            Value::Ref(_) => match self.get(value) {
                Some(obj) => obj,
                None => return "an invalid reference".into(),
            },
        };
        match obj {
            Obj::Str(_) => "a str".into(),
            Obj::Bytes(_) => "bytes".into(),
            Obj::List(items) => format!("a list of {}", items.len()),
            Obj::Tuple(items) => format!("a tuple of {}", items.len()),
            Obj::Dict(_) => "a dict".into(),
            Obj::Set(_) => "a set".into(),
            Obj::Global { module, name } => format!("the global {}.{}", cut(module), cut(name)),
            Obj::Object { callable, .. } => match self.global(*callable) {
                Some((module, name)) => format!("an object made by {}.{}", cut(module), cut(name)),
                None => "an object made by a computed callable".into(),
            },
        }
    }
}

/// A name from the pickle for an error message, cut short.
pub(super) fn cut(text: &str) -> Cow<'_, str> {
    const MAX: usize = 60;
    match text.char_indices().nth(MAX) {
        Some((end, _)) => format!("{}…", &text[..end]).into(),
        None => text.into(),
    }
}
