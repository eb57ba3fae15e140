//! `BatchEnv`: many environments stepped in parallel into preallocated buffers.
