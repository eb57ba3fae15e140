//! Python binding of avsim. This crate only translates: it extracts arguments with the GIL held,
//! runs the core inside `pool::detach` (GIL released, on a thread pool that survives `fork`), and maps [`avsim::Error`] to Python exceptions.
//! No simulation logic lives here.

mod acoustics;
mod args;
mod audio;
mod benchmark;
mod env;
mod errors;
mod export;
mod nav;
mod pool;
mod render;
mod scene;
mod testing;
mod value;

use pyo3::prelude::*;

/// The native module `avsim._native`.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    scene::register(m)?;
    nav::register(m)?;
    audio::register(m)?;
    benchmark::register(m)?;
    acoustics::register(m)?;
    env::register(m)?;
    export::register(m)?;
    testing::register(m)?;
    Ok(())
}
