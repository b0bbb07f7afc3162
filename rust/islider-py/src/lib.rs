//! pyo3 bindings of islider-core as the module `islider_rs._core`.
//! This layer converts Python values to core types and back; the core
//! checks every rule and holds all the physics. One file per wrapped
//! concept: `vocab` (the tables), `params` (a design alone), `kinematics`,
//! `cam` (the cam rise laws), `pressure` (the pressure cylinder's force), `simulate` (one run), `batch` (many
//! designs); `convert` and `errors` are the two ways across the boundary,
//! `interrupt` the GIL-free, Ctrl-C-aware execution on cached thread pools.

mod batch;
mod cam;
mod convert;
mod errors;
mod interrupt;
mod kinematics;
mod load_limits;
mod motor;
mod params;
mod pressure;
mod simulate;
mod vocab;

use pyo3::prelude::*;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    errors::register(m)?;
    if let Some(msg) = islider_core::batch::isa::request_error() {
        return Err(pyo3::exceptions::PyValueError::new_err(msg));
    }
    let isa = islider_core::batch::isa::Isa::current();
    m.add("KERNEL", isa.name())?;
    m.add("LANES", isa.lanes())?;
    m.add("MAX_THREADS", islider_core::batch::parallel::max_threads())?;
    m.add_function(wrap_pyfunction!(vocab::vocabulary, m)?)?;
    m.add_function(wrap_pyfunction!(vocab::lookup, m)?)?;
    m.add_function(wrap_pyfunction!(params::validate_params, m)?)?;
    m.add_function(wrap_pyfunction!(params::validate_drive, m)?)?;
    m.add_function(wrap_pyfunction!(params::validate_run_options, m)?)?;
    m.add_function(wrap_pyfunction!(params::critical_angles, m)?)?;
    m.add_function(wrap_pyfunction!(params::dwell_angles, m)?)?;
    m.add_function(wrap_pyfunction!(params::design_stops, m)?)?;
    m.add_function(wrap_pyfunction!(kinematics::kinematics_py, m)?)?;
    m.add_function(wrap_pyfunction!(kinematics::reduced_dynamics, m)?)?;
    m.add_function(wrap_pyfunction!(motor::validate_motor_limits, m)?)?;
    m.add_function(wrap_pyfunction!(motor::check_motor, m)?)?;
    m.add_function(wrap_pyfunction!(motor::load_inertia, m)?)?;
    m.add_function(wrap_pyfunction!(load_limits::validate_load_limits, m)?)?;
    m.add_function(wrap_pyfunction!(load_limits::check_loads, m)?)?;
    m.add_function(wrap_pyfunction!(pressure::cylinder_force, m)?)?;
    m.add_function(wrap_pyfunction!(pressure::pressure_for_force, m)?)?;
    m.add_function(wrap_pyfunction!(cam::cam_law, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(batch::simulate_batch, m)?)?;
    m.add_function(wrap_pyfunction!(batch::dwell_map, m)?)?;
    m.add_function(wrap_pyfunction!(batch::check_batch, m)?)?;
    m.add_function(wrap_pyfunction!(batch::record_times, m)?)?;
    Ok(())
}
