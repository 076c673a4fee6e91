//! `nasch._nasch`: the native half of the Python package `nasch`.
//!
//! Every function writes the config a user would write (TOML), validates it with
//! `nasch_panels::config`, runs it with `nasch_panels::runner` and hands the numbers back as NumPy
//! arrays: the same validation, runner, theory code and CSV writers as `cargo xtask figures`,
//! so the same parameters and seed give the same bits, and a bad argument gets the config's
//! own message (as a `ValueError` naming the Python parameter). Nothing here simulates or
//! computes a theory itself.
//!
//! Long runs happen on a worker thread without the GIL; the calling thread checks for signals
//! every 50 ms and, on Ctrl-C, tells the runner to stop (it does within milliseconds) and
//! raises `KeyboardInterrupt`. Nothing is written anywhere.

mod arrays;
mod config;
mod config_file;
mod interrupt;
mod progress;
mod simulate;
mod space_time;
mod sweep;
mod theory;

use pyo3::prelude::*;

/// The words a config (and so a call) may use for the enumerated parameters, from the
/// registries, so that the Python `Literal` types can be tested against them.
fn words(py: Python<'_>) -> PyResult<Bound<'_, pyo3::types::PyDict>> {
    use nasch_panels::config::{BoundaryName, InitialName, ModelKind, ObservableName, TheoryName};
    let d = pyo3::types::PyDict::new(py);
    let words: [(&str, Vec<&str>); 5] = [
        ("model", ModelKind::ALL.iter().map(|m| m.as_str()).collect()),
        (
            "source",
            TheoryName::ALL.iter().map(|t| t.as_str()).collect(),
        ),
        (
            "initial",
            InitialName::ALL.iter().map(|i| i.as_str()).collect(),
        ),
        (
            "observable",
            ObservableName::ALL.iter().map(|o| o.as_str()).collect(),
        ),
        (
            "boundary",
            BoundaryName::ALL.iter().map(|b| b.as_str()).collect(),
        ),
    ];
    for (key, list) in words {
        d.set_item(key, list)?;
    }
    Ok(d)
}

#[pymodule]
fn _nasch(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(simulate::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(theory::theory, m)?)?;
    m.add_function(wrap_pyfunction!(space_time::space_time, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep, m)?)?;
    m.add_function(wrap_pyfunction!(config_file::load_panel, m)?)?;
    m.add_function(wrap_pyfunction!(config_file::run_config, m)?)?;
    m.add("EMPTY", nasch_core::SpaceTime::EMPTY)?;
    m.add("WORDS", words(m.py())?)?;
    Ok(())
}
