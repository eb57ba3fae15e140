//! Caller-owned buffers: borrowed by name for one call, checked against the batch's
//! [`BufferSpec`]s, and cut into one slot per env, generically from the spec table.

use super::spec::{BufferSpec, DType, Field, Twin, NUM_FIELDS};
use crate::error::{Error, Result};
use std::collections::HashMap;

/// A mutable view of one caller-owned buffer (or of one env's part of it).
#[derive(Debug)]
pub enum BufferMut<'a> {
    /// `float32` data.
    F32(&'a mut [f32]),
    /// `uint8` data.
    U8(&'a mut [u8]),
    /// `bool` data.
    Bool(&'a mut [bool]),
    /// `int64` data.
    I64(&'a mut [i64]),
}

impl<'a> BufferMut<'a> {
    fn dtype(&self) -> DType {
        match self {
            BufferMut::F32(_) => DType::F32,
            BufferMut::U8(_) => DType::U8,
            BufferMut::Bool(_) => DType::Bool,
            BufferMut::I64(_) => DType::I64,
        }
    }

    fn len(&self) -> usize {
        match self {
            BufferMut::F32(s) => s.len(),
            BufferMut::U8(s) => s.len(),
            BufferMut::Bool(s) => s.len(),
            BufferMut::I64(s) => s.len(),
        }
    }

    /// Consecutive parts of `per_env` elements, one per env.
    fn into_envs(self, per_env: usize) -> impl Iterator<Item = BufferMut<'a>> {
        let per_env = per_env.max(1);
        let (mut f, mut u, mut b, mut i) = (None, None, None, None);
        match self {
            BufferMut::F32(s) => f = Some(s.chunks_mut(per_env).map(BufferMut::F32)),
            BufferMut::U8(s) => u = Some(s.chunks_mut(per_env).map(BufferMut::U8)),
            BufferMut::Bool(s) => b = Some(s.chunks_mut(per_env).map(BufferMut::Bool)),
            BufferMut::I64(s) => i = Some(s.chunks_mut(per_env).map(BufferMut::I64)),
        }
        f.into_iter()
            .flatten()
            .chain(u.into_iter().flatten())
            .chain(b.into_iter().flatten())
            .chain(i.into_iter().flatten())
    }
}

/// Every buffer of a batch, borrowed from the caller for one call, by name.
pub struct Buffers<'a> {
    named: HashMap<String, BufferMut<'a>>,
}

impl<'a> Buffers<'a> {
    /// Collects buffers by name (see [`super::BatchEnv::buffer_specs`]); names, types and lengths
    /// are checked by the batch, against its specs.
    pub fn from_named(named: HashMap<String, BufferMut<'a>>) -> Result<Buffers<'a>> {
        Ok(Buffers { named })
    }

    /// Checks every buffer against `specs` (present, of its type and of `num_envs × shape`
    /// elements, nothing else given) and cuts them into one [`EnvSlots`] per env.
    pub(crate) fn into_env_slots(mut self, specs: &[BufferSpec], num_envs: usize) -> Result<Vec<EnvSlots<'a>>> {
        let mut slots: Vec<EnvSlots<'a>> = (0..num_envs).map(|_| EnvSlots::default()).collect();
        for spec in specs {
            let name = spec.name.as_str();
            let buffer = self.named.remove(name).ok_or_else(|| Error::invalid("buffer", name, "is missing"))?;
            if buffer.dtype() != spec.dtype {
                return Err(Error::invalid("buffer", name, format!("expected {}", spec.dtype.numpy_name())));
            }
            let want = spec.len_per_env() * num_envs;
            if buffer.len() != want {
                return Err(Error::invalid("buffer", name, format!("has {} elements, expected {want}", buffer.len())));
            }
            for (slot, part) in slots.iter_mut().zip(buffer.into_envs(spec.len_per_env())) {
                *slot.get_mut(spec.field, spec.twin) = Some(part);
            }
        }
        if let Some(name) = self.named.keys().next() {
            return Err(Error::invalid("buffer", name, "is not a buffer of this configuration"));
        }
        Ok(slots)
    }
}

/// One env's part of every buffer, by field and twin (`None` where the field is off).
#[derive(Debug)]
pub(crate) struct EnvSlots<'a> {
    current: [Option<BufferMut<'a>>; NUM_FIELDS],
    last: [Option<BufferMut<'a>>; NUM_FIELDS],
}

impl Default for EnvSlots<'_> {
    fn default() -> Self {
        EnvSlots { current: std::array::from_fn(|_| None), last: std::array::from_fn(|_| None) }
    }
}

impl<'a> EnvSlots<'a> {
    fn get_mut(&mut self, field: Field, twin: Twin) -> &mut Option<BufferMut<'a>> {
        match twin {
            Twin::Current => &mut self.current[field as usize],
            Twin::Final => &mut self.last[field as usize],
        }
    }

    /// Takes the slots of `twin` out, with their fields, in table order.
    pub(crate) fn take(&mut self, twin: Twin) -> impl Iterator<Item = (Field, BufferMut<'a>)> + '_ {
        let row = match twin {
            Twin::Current => &mut self.current,
            Twin::Final => &mut self.last,
        };
        row.iter_mut().zip(super::spec::FIELDS).filter_map(|(slot, spec)| Some((spec.field, slot.take()?)))
    }
}

/// Caller-side storage for tests and Rust users: one `Vec` per buffer spec.
pub struct OwnedBuffers {
    /// `float32` buffers, by name.
    pub f32s: HashMap<String, Vec<f32>>,
    /// `uint8` buffers.
    pub u8s: HashMap<String, Vec<u8>>,
    /// `bool` buffers.
    pub bools: HashMap<String, Vec<bool>>,
    /// `int64` buffers.
    pub i64s: HashMap<String, Vec<i64>>,
}

impl OwnedBuffers {
    /// Allocates every buffer of `specs` (a batch's [`super::BatchEnv::buffer_specs`]) for
    /// `num_envs` envs.
    pub fn new(specs: &[BufferSpec], num_envs: usize) -> OwnedBuffers {
        let mut owned =
            OwnedBuffers { f32s: HashMap::new(), u8s: HashMap::new(), bools: HashMap::new(), i64s: HashMap::new() };
        for spec in specs {
            let len = spec.len_per_env() * num_envs;
            match spec.dtype {
                DType::F32 => drop(owned.f32s.insert(spec.name.clone(), vec![0.0; len])),
                DType::U8 => drop(owned.u8s.insert(spec.name.clone(), vec![0; len])),
                DType::Bool => drop(owned.bools.insert(spec.name.clone(), vec![false; len])),
                DType::I64 => drop(owned.i64s.insert(spec.name.clone(), vec![0; len])),
            }
        }
        owned
    }

    /// Borrows everything for one call.
    pub fn buffers(&mut self) -> Result<Buffers<'_>> {
        let mut named: HashMap<String, BufferMut<'_>> = HashMap::new();
        named.extend(self.f32s.iter_mut().map(|(k, v)| (k.clone(), BufferMut::F32(v.as_mut_slice()))));
        named.extend(self.u8s.iter_mut().map(|(k, v)| (k.clone(), BufferMut::U8(v.as_mut_slice()))));
        named.extend(self.bools.iter_mut().map(|(k, v)| (k.clone(), BufferMut::Bool(v.as_mut_slice()))));
        named.extend(self.i64s.iter_mut().map(|(k, v)| (k.clone(), BufferMut::I64(v.as_mut_slice()))));
        Buffers::from_named(named)
    }
}
