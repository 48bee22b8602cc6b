//! The native module `isac_uav_usv._native` of the Python package: thin bindings over the
//! library surface of `scenarios`, `planner` and `sim`. The package's Python files
//! (`python/isac_uav_usv/`) hold the documented surface and the Gymnasium environment; this
//! module converts values and errors:
//!
//! - every call that plans or simulates releases the GIL while Rust works;
//! - bad input is a `ValueError` with the CLI's one-line message (the field and its allowed
//!   range), a plan that fails is the package's `PlanError`, a file that cannot be written an
//!   `OSError`;
//! - tables of numbers come back as numpy arrays, everything else as plain Python values
//!   (through `serde_json`, so a dict is the JSON file the CLI writes).

mod convert;
mod env;
mod plan;
mod scenario;
mod studies;

use pyo3::prelude::*;

pyo3::create_exception!(
    isac_uav_usv,
    PlanError,
    pyo3::exceptions::PyRuntimeError,
    "The planner could not plan the scenario (the message says which step and why)."
);

/// Runs `f` on a rayon pool of its own, made for the call. The planner's parallel loops use the
/// pool they run on; rayon's global pool, once started in a process, is dead in a child forked
/// from it (Gymnasium's `AsyncVectorEnv` and `multiprocessing` fork on Linux), and a plan in the
/// child would wait for it forever. A pool per call costs microseconds against a plan's
/// milliseconds to seconds.
pub fn in_own_pool<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    match rayon::ThreadPoolBuilder::new()
        .num_threads(sim::default_jobs())
        .build()
    {
        Ok(pool) => pool.install(f),
        Err(_) => f(),
    }
}

/// The module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("PlanError", m.py().get_type::<PlanError>())?;
    m.add("RECORDING", sim::RECORDING)?;
    m.add_function(wrap_pyfunction!(scenario::builtin_scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::load_builtin, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::load_file, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::load_dict, m)?)?;
    m.add_function(wrap_pyfunction!(plan::plan, m)?)?;
    m.add_function(wrap_pyfunction!(studies::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(studies::monte_carlo, m)?)?;
    m.add_function(wrap_pyfunction!(studies::compare, m)?)?;
    m.add_function(wrap_pyfunction!(studies::sweep, m)?)?;
    m.add_class::<scenario::Scenario>()?;
    m.add_class::<plan::Plan>()?;
    m.add_class::<env::NativeEnv>()?;
    Ok(())
}
