//! Python extension module `gramian._core`: conversion, GIL release and error
//! mapping only. The numerics are in `gramian-core`.

mod balance;
mod compensator;
mod convert;
mod decompose;
mod dominant;
mod errors;
mod generalized;
mod interconnect;
mod limited;
mod linalg;
mod modal;
mod plant;
mod qz;
mod riccati;
mod sign;
mod smith;
mod systems;
mod weighted;

use pyo3::prelude::*;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    linalg::register(m)?;
    riccati::register(m)?;
    systems::register(m)?;
    decompose::register(m)?;
    dominant::register(m)?;
    interconnect::register(m)?;
    weighted::register(m)?;
    plant::register(m)?;
    qz::register(m)?;
    compensator::register(m)?;
    sign::register(m)?;
    smith::register(m)?;
    modal::register(m)?;
    generalized::register(m)?;
    limited::register(m)?;
    balance::register(m)
}
