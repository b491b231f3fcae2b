//! `demfat._core`: the Rust core behind the Python package. Each function
//! runs the same library code as the command line and writes the same
//! files; the Python layer reads them back as DataFrames.
//!
//! A case comes as `(kind, source)`: `("path", "cases/x.toml")` or
//! `("json", text)` for a dict of the TOML tables. Bad input raises
//! `ValueError` with the CLI's exit-2 line less its `error: ` prefix, a
//! failed run `RuntimeError`, an output folder that cannot be written
//! `OSError`. Runs go on a worker thread while the caller's thread waits
//! with the GIL released and checks for signals, so Ctrl-C stops the run
//! at its next step (writing its checkpoint and outputs) and then raises
//! `KeyboardInterrupt`.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc};
use std::time::Duration;

use demfat::case::Case;
use demfat::laws::damage::{L2r, LoadRatio};
use demfat::runner::{run_case, Failure, RunOptions};
use demfat::studies::{kcal, sweep};
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;

/// A case's text, the folder its relative paths start from, and the label
/// its messages start with (the path as given, or `<dict>`).
struct Source {
    text: String,
    folder: Option<PathBuf>,
    label: String,
}

impl Source {
    fn read(kind: &str, source: &str) -> PyResult<Self> {
        match kind {
            "path" => {
                let path = Path::new(source);
                let text = std::fs::read_to_string(path).map_err(|e| {
                    PyValueError::new_err(format!("{source}: cannot read the case file: {e}"))
                })?;
                Ok(Self {
                    text,
                    folder: path.parent().map(Path::to_path_buf),
                    label: source.to_string(),
                })
            }
            "json" => Ok(Self {
                text: toml_of_json(source)?,
                folder: None,
                label: "<dict>".to_string(),
            }),
            _ => Err(PyValueError::new_err(format!(
                "case kind '{kind}': expected 'path' or 'json'"
            ))),
        }
    }

    fn case(&self) -> PyResult<Case> {
        Case::from_toml_in(&self.text, self.folder.as_deref())
            .map_err(|e| self.input_error(&e.to_string()))
    }

    fn input_error(&self, msg: &str) -> PyErr {
        PyValueError::new_err(format!("{}: {msg}", self.label))
    }
}

/// The TOML text of a case given as JSON (a dict of the TOML tables).
fn toml_of_json(json: &str) -> PyResult<String> {
    let value: serde_json::Value = serde_json::from_str(json)
        .map_err(|e| PyValueError::new_err(format!("<dict>: not a case: {e}")))?;
    let table: toml::Table = serde_json::from_value(value).map_err(|e| {
        PyValueError::new_err(format!(
            "<dict>: a case is a dict of tables with str keys and numbers, strings, \
             booleans, lists or dicts as values (no None): {e}"
        ))
    })?;
    toml::to_string(&table).map_err(|e| PyValueError::new_err(format!("<dict>: {e}")))
}

/// Runs `work` on a worker thread; the calling thread waits without the
/// GIL and checks for signals every 50 ms. A signal's exception (Ctrl-C:
/// `KeyboardInterrupt`) sets the flag `work` watches, waits for it to
/// finish its step and write its files, then is raised.
fn interruptible<R: Send + 'static>(
    py: Python<'_>,
    work: impl FnOnce(&AtomicBool) -> R + Send + 'static,
) -> PyResult<R> {
    let flag = Arc::new(AtomicBool::new(false));
    let (tx, rx) = mpsc::channel();
    let worker_flag = flag.clone();
    let handle = std::thread::spawn(move || {
        let _ = tx.send(work(&worker_flag));
    });
    let mut signal: Option<PyErr> = None;
    let mut rx = rx;
    let result = loop {
        // The receiver goes into the GIL-free wait and comes back with it.
        let (got, back) = py.detach(move || (rx.recv_timeout(Duration::from_millis(50)), rx));
        rx = back;
        match got {
            Ok(r) => break Some(r),
            Err(mpsc::RecvTimeoutError::Disconnected) => break None,
            Err(mpsc::RecvTimeoutError::Timeout) => {}
        }
        if signal.is_none() {
            if let Err(e) = py.check_signals() {
                flag.store(true, Ordering::SeqCst);
                signal = Some(e);
            }
        }
    };
    let _ = handle.join();
    if let Some(e) = signal {
        return Err(e);
    }
    result.ok_or_else(|| PyRuntimeError::new_err("demfat: the run stopped with an internal error"))
}

/// Runs a case into `out` (history.csv, events.csv, summary.json and the
/// rest the case asks for).
#[pyfunction]
#[pyo3(signature = (kind, source, out, progress=false, threads=None, resume=false, allow_large=false))]
#[allow(clippy::too_many_arguments)]
fn run(
    py: Python<'_>,
    kind: &str,
    source: &str,
    out: PathBuf,
    progress: bool,
    threads: Option<usize>,
    resume: bool,
    allow_large: bool,
) -> PyResult<()> {
    let src = Source::read(kind, source)?;
    let case = src.case()?;
    if threads == Some(0) {
        return Err(PyValueError::new_err(
            "threads = 0: give at least 1 (or None: one per core)",
        ));
    }
    let outcome = interruptible(py, move |interrupt| {
        let opts = RunOptions {
            out: Some(&out),
            progress,
            interrupt,
            resume,
            threads,
            allow_large,
        };
        run_case(&case, &opts).map(|_| ())
    })?;
    match outcome {
        Ok(()) => Ok(()),
        Err(Failure::Input(msg)) => Err(src.input_error(&msg)),
        Err(Failure::Output(e)) => Err(PyOSError::new_err(format!(
            "{}: cannot write to the output folder: {e}",
            src.label
        ))),
        Err(e) => Err(PyRuntimeError::new_err(format!("{}: {e}", src.label))),
    }
}

/// Runs a sweep into `out` (sweep.csv and one folder per member); returns
/// the members' folder names in sweep.csv's row order.
#[pyfunction]
#[pyo3(signature = (kind, source, vary, out, jobs=None))]
fn run_sweep(
    py: Python<'_>,
    kind: &str,
    source: &str,
    vary: Vec<String>,
    out: PathBuf,
    jobs: Option<usize>,
) -> PyResult<Vec<String>> {
    let src = Source::read(kind, source)?;
    let (vary, members) = sweep::plan(&src.text, &vary).map_err(|e| src.input_error(&e))?;
    if jobs == Some(0) {
        return Err(PyValueError::new_err(
            "jobs = 0: give at least 1 (or None: one per core)",
        ));
    }
    let folders = members.iter().map(|m| m.folder.clone()).collect();
    let (label, text) = (src.label.clone(), src.text.clone());
    interruptible(py, move |interrupt| {
        sweep::run(&text, &members, &vary, &out, jobs, interrupt)
    })?
    .map_err(|e| PyOSError::new_err(format!("{label}: {e}")))?;
    Ok(folders)
}

/// The static K-calibration of the case's crack or first cut into
/// `out/kcal.csv`.
#[pyfunction]
fn run_kcal(py: Python<'_>, kind: &str, source: &str, out: PathBuf) -> PyResult<()> {
    let src = Source::read(kind, source)?;
    let case = src.case()?;
    let calibration = interruptible(py, move |_| kcal::Calibration::of(&case))?;
    let calibration = match calibration {
        Ok(c) => c,
        Err(kcal::KcalError::Input(msg)) => return Err(src.input_error(&msg)),
        Err(e) => return Err(PyRuntimeError::new_err(format!("{}: {e}", src.label))),
    };
    calibration.write(&out.join("kcal.csv")).map_err(|e| {
        PyOSError::new_err(format!(
            "{}: cannot write to the output folder: {e}",
            out.display()
        ))
    })
}

/// Checks a case without running it; returns its TOML text as read.
#[pyfunction]
fn check(kind: &str, source: &str) -> PyResult<String> {
    let src = Source::read(kind, source)?;
    src.case()?;
    Ok(src.text)
}

/// The L2R law of the parameters, or a ValueError naming the bad one.
fn law(alpha: f64, beta: f64, c: f64) -> PyResult<L2r> {
    if !(alpha.is_finite() && alpha < 1.0) {
        return Err(PyValueError::new_err(format!(
            "alpha = {alpha}: must be < 1"
        )));
    }
    if !(beta.is_finite() && beta > -1.0) {
        return Err(PyValueError::new_err(format!(
            "beta = {beta}: must be > -1"
        )));
    }
    if !(c.is_finite() && c > 0.0) {
        return Err(PyValueError::new_err(format!("c = {c}: must be > 0")));
    }
    Ok(L2r { alpha, beta, c })
}

fn ratio(r: f64) -> PyResult<LoadRatio> {
    LoadRatio::new(r).ok_or_else(|| PyValueError::new_err(format!("ratio = {r}: must be < 1")))
}

/// Imposed strain or imposed stress on a material of modulus E (Pa).
enum Control {
    Strain,
    Stress(f64),
}

impl Control {
    fn of(control: &str, young: Option<f64>) -> PyResult<Self> {
        match (control, young) {
            ("strain", _) => Ok(Self::Strain),
            ("stress", Some(e)) if e > 0.0 => Ok(Self::Stress(e)),
            ("stress", _) => Err(PyValueError::new_err(
                "control = 'stress' needs young (Pa, > 0)",
            )),
            _ => Err(PyValueError::new_err(format!(
                "control = '{control}': expected 'strain' or 'stress'"
            ))),
        }
    }
}

/// `strain(law, a, R, v)` or `stress(law, a, E, R, v)` of the law
/// (α, β, C) at every point (amplitude, ratio, value).
#[allow(clippy::too_many_arguments)]
fn pointwise(
    (control, young): (&str, Option<f64>),
    (alpha, beta, c): (f64, f64, f64),
    amplitude: &[f64],
    ratios: &[f64],
    values: &[f64],
    name: &str,
    strain: fn(&L2r, f64, LoadRatio, f64) -> f64,
    stress: fn(&L2r, f64, f64, LoadRatio, f64) -> f64,
) -> PyResult<Vec<f64>> {
    let law = law(alpha, beta, c)?;
    let control = Control::of(control, young)?;
    if amplitude.len() != values.len() || ratios.len() != values.len() {
        return Err(PyValueError::new_err(format!(
            "amplitude, ratio and {name} must have one value each per point"
        )));
    }
    amplitude
        .iter()
        .zip(ratios)
        .zip(values)
        .map(|((&a, &r), &v)| {
            let r = ratio(r)?;
            Ok(match control {
                Control::Strain => strain(&law, a, r, v),
                Control::Stress(e) => stress(&law, a, e, r, v),
            })
        })
        .collect()
}

/// The homogeneous L2R state's cycles to reach each damage (SPEC §3,
/// `demfat::theory`): imposed strain amplitudes, or imposed stresses (Pa)
/// on a material of modulus `young` (Pa).
#[pyfunction]
#[pyo3(signature = (control, alpha, beta, c, amplitude, ratios, damage, young=None))]
#[allow(clippy::too_many_arguments)]
fn cycles_to_damage(
    control: &str,
    alpha: f64,
    beta: f64,
    c: f64,
    amplitude: Vec<f64>,
    ratios: Vec<f64>,
    damage: Vec<f64>,
    young: Option<f64>,
) -> PyResult<Vec<f64>> {
    pointwise(
        (control, young),
        (alpha, beta, c),
        &amplitude,
        &ratios,
        &damage,
        "damage",
        demfat::theory::strain_cycles_to_damage,
        demfat::theory::stress_cycles_to_damage,
    )
}

/// The homogeneous L2R state's damage after each number of cycles, the
/// inverse of [`cycles_to_damage`].
#[pyfunction]
#[pyo3(signature = (control, alpha, beta, c, amplitude, ratios, cycles, young=None))]
#[allow(clippy::too_many_arguments)]
fn damage_after(
    control: &str,
    alpha: f64,
    beta: f64,
    c: f64,
    amplitude: Vec<f64>,
    ratios: Vec<f64>,
    cycles: Vec<f64>,
    young: Option<f64>,
) -> PyResult<Vec<f64>> {
    pointwise(
        (control, young),
        (alpha, beta, c),
        &amplitude,
        &ratios,
        &cycles,
        "cycles",
        demfat::theory::strain_damage_after,
        demfat::theory::stress_damage_after,
    )
}

/// The Rust core.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(run_sweep, m)?)?;
    m.add_function(wrap_pyfunction!(run_kcal, m)?)?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(cycles_to_damage, m)?)?;
    m.add_function(wrap_pyfunction!(damage_after, m)?)?;
    Ok(())
}
