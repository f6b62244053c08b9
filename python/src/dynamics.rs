//! Simulation, modes, frequency response and the linear model
//! (`pancat simulate`, `modes`, `freq`), from JSON text to NumPy arrays.

use std::time::Instant;

use numpy::ndarray::{Array2, Array3};
use numpy::{Complex64, PyArray1, PyArray2, PyArray3, PyReadonlyArray1, ToPyArray};
use pancat_sim::linear::{freq_report, CatenarySpring, Frequencies, LinearSource};
use pancat_sim::trace::History;
use pancat_sim::{Catenary, RunOptions, System, SystemSpec};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::{to_json, value_error};

/// Registers this file's functions and classes.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_many, m)?)?;
    m.add_function(wrap_pyfunction!(history_columns, m)?)?;
    m.add_function(wrap_pyfunction!(modes, m)?)?;
    m.add_function(wrap_pyfunction!(freq, m)?)?;
    m.add_function(wrap_pyfunction!(linear, m)?)?;
    m.add_function(wrap_pyfunction!(bench_rust_api, m)?)?;
    m.add_function(wrap_pyfunction!(with_overrides, m)?)?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_class::<Modes>()?;
    Ok(())
}

/// The JSON text with `PATH=VALUE` overrides applied, as the CLI's `--set`
/// applies them ([`pancat_sim::spec::json_with_overrides`]).
#[pyfunction]
fn with_overrides(text: &str, overrides: Vec<String>) -> PyResult<String> {
    let v = pancat_sim::spec::json_with_overrides(text, &overrides).map_err(value_error)?;
    to_json(&v)
}

/// `pancat check --json`: a system's filtered statistics against a limits
/// file (both JSON text), as JSON text.
#[pyfunction]
fn check(py: Python<'_>, system_json: &str, limits_json: &str) -> PyResult<String> {
    let report = py
        .detach(|| {
            let spec = SystemSpec::from_json(system_json)?;
            let limits = pancat_sim::Limits::from_json(limits_json)?;
            pancat_sim::statistics::check(&spec, &limits)
        })
        .map_err(value_error)?;
    to_json(&report)
}

fn load(text: &str, speed_kmh: Option<f64>) -> Result<System, pancat_sim::SimError> {
    let mut spec = SystemSpec::from_json(text)?;
    if let Some(v) = speed_kmh {
        spec.speed_kmh = v;
    }
    System::from_spec(&spec)
}

/// Runs a system (JSON text): the report as JSON text (what `pancat
/// simulate --json` prints), and with `history_every` the histories, one
/// dict of 1-D arrays per pantograph named as [`History::COLUMNS`].
#[pyfunction]
#[pyo3(signature = (system_json, speed_kmh=None, history_every=None))]
fn simulate<'py>(
    py: Python<'py>,
    system_json: &str,
    speed_kmh: Option<f64>,
    history_every: Option<usize>,
) -> PyResult<(String, Option<Bound<'py, PyList>>)> {
    if history_every == Some(0) {
        return Err(pyo3::exceptions::PyValueError::new_err(
            "history_every: must be at least 1 (1 records every step), got 0",
        ));
    }
    // As `pancat simulate --json`: with the filtered statistics.
    let opts = RunOptions {
        history_every,
        statistics: true,
        ..RunOptions::default()
    };
    let (report, n_pantographs) = py
        .detach(|| {
            let sys = load(system_json, speed_kmh)?;
            pancat_sim::simulate(&sys, &opts).map(|r| (r, sys.pantographs().len()))
        })
        .map_err(value_error)?;
    let summary = to_json(&report)?;
    let history = match &report.history {
        None => None,
        Some(h) => {
            let list = PyList::empty(py);
            for p in 0..n_pantographs {
                let d = PyDict::new(py);
                for (name, values) in h.columns(p) {
                    d.set_item(name, PyArray1::from_vec(py, values))?;
                }
                list.append(d)?;
            }
            Some(list)
        }
    };
    Ok((summary, history))
}

/// Runs every system of `systems_json` (JSON texts), four at a time in
/// lanes where they can be ([`pancat_studies::analyses::simulate_many`]):
/// for each, its report as JSON text or why it cannot run, in order.
#[pyfunction]
#[pyo3(signature = (systems_json, statistics=false))]
fn simulate_many(
    py: Python<'_>,
    systems_json: Vec<String>,
    statistics: bool,
) -> PyResult<Vec<(Option<String>, Option<String>)>> {
    let opts = RunOptions {
        statistics,
        ..RunOptions::default()
    };
    let results: Vec<Result<pancat_sim::RunReport, String>> = py.detach(|| {
        let specs: Vec<Result<SystemSpec, String>> = systems_json
            .iter()
            .map(|t| SystemSpec::from_json(t).map_err(|e| e.to_string()))
            .collect();
        let valid: Vec<SystemSpec> = specs
            .iter()
            .filter_map(|s| s.as_ref().ok().cloned())
            .collect();
        let modes = pancat_studies::analyses::ModesCache::default();
        let mut runs = pancat_studies::analyses::simulate_many(&valid, &opts, &modes).into_iter();
        specs
            .into_iter()
            .map(|s| {
                s.and_then(|_| match runs.next() {
                    Some(r) => r.map_err(|e| e.to_string()),
                    None => Err("not run".to_string()),
                })
            })
            .collect()
    });
    results
        .into_iter()
        .map(|r| match r {
            Ok(report) => Ok((Some(to_json(&report)?), None)),
            Err(e) => Ok((None, Some(e))),
        })
        .collect()
}

/// The names of a history's columns, in order (the CSV's header).
#[pyfunction]
fn history_columns() -> Vec<&'static str> {
    History::COLUMNS.to_vec()
}

/// Times `runs` runs through the Rust API (parse, build with modes,
/// simulate without a history), s in all: the reference of the Python
/// package's benchmark (`python/benchmarks/simulate.py`).
#[pyfunction]
fn bench_rust_api(
    py: Python<'_>,
    system_json: &str,
    speed_kmh: Option<f64>,
    runs: usize,
) -> PyResult<f64> {
    py.detach(|| {
        let start = Instant::now();
        for _ in 0..runs {
            let sys = load(system_json, speed_kmh)?;
            let report = pancat_sim::simulate(&sys, &RunOptions::default())?;
            std::hint::black_box(&report);
        }
        Ok(start.elapsed().as_secs_f64())
    })
    .map_err(|e: pancat_sim::SimError| value_error(e))
}

/// Contact-wire and messenger shapes, each n_modes × positions.
type Shapes<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>);

/// A catenary's kept natural modes (mass-normalised), as `pancat modes`
/// lists them, with their shapes along the catenary.
#[pyclass(frozen, module = "pancat")]
struct Modes {
    inner: pancat_sim::Modes,
}

/// Computes the modes of a catenary description or of a system's
/// catenary (JSON text).
#[pyfunction]
fn modes(py: Python<'_>, description_json: &str) -> PyResult<Modes> {
    py.detach(|| {
        let cat = Catenary::from_json_or_system(description_json)?;
        pancat_sim::Modes::compute(&cat)
    })
    .map(|inner| Modes { inner })
    .map_err(value_error)
}

#[pymethods]
impl Modes {
    /// Natural frequencies of the kept modes, Hz, ascending.
    #[getter]
    fn frequencies_hz<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let f: Vec<f64> = self.inner.report().iter().map(|m| m.frequency_hz).collect();
        PyArray1::from_vec(py, f)
    }

    /// Modal masses, kg, for each shape scaled to a largest displacement
    /// of 1 m on either wire (the thesis's convention; `pancat modes`).
    #[getter]
    fn modal_masses<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let m: Vec<f64> = self.inner.report().iter().map(|m| m.modal_mass).collect();
        PyArray1::from_vec(py, m)
    }

    /// Number of kept modes.
    #[getter]
    fn n_modes(&self) -> usize {
        self.inner.n_modes()
    }

    /// Catenary length, m.
    #[getter]
    fn length(&self) -> f64 {
        self.inner.catenary().length()
    }

    /// Sine terms M per wire.
    #[getter]
    fn sine_terms(&self) -> usize {
        self.inner.catenary().sine_terms()
    }

    /// Wave speed sqrt(ΣT/Σρ), m/s.
    #[getter]
    fn wave_speed(&self) -> f64 {
        self.inner.catenary().wave_speed()
    }

    /// What `pancat modes --json` prints, as a dict.
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text = to_json(&serde_json::json!({
            "wave_speed": self.inner.catenary().wave_speed(),
            "sine_terms": self.inner.catenary().sine_terms(),
            "modes": self.inner.report(),
        }))?;
        py.import("json")?.call_method1("loads", (text,))
    }

    /// The mass-normalised shapes at positions `x` (m): (contact wire,
    /// messenger), each an array of shape (n_modes, len(x)), m per unit
    /// modal coordinate.
    fn shapes<'py>(&self, py: Python<'py>, x: PyReadonlyArray1<'py, f64>) -> PyResult<Shapes<'py>> {
        let x = x.as_array().to_vec();
        let length = self.inner.catenary().length();
        if let Some((i, v)) = x
            .iter()
            .enumerate()
            .find(|(_, v)| !(v.is_finite() && (0.0..=length).contains(*v)))
        {
            return Err(value_error(format!(
                "x[{i}]: must lie on the catenary (0 to {length} m), got {v}"
            )));
        }
        let n = self.inner.n_modes();
        let (cw, ms) = py.detach(|| {
            let mut z = vec![0.0; n];
            let mut cw = Array2::<f64>::zeros((n, x.len()));
            let mut ms = Array2::<f64>::zeros((n, x.len()));
            for i in 0..n {
                z[i] = 1.0;
                for (j, &xj) in x.iter().enumerate() {
                    cw[(i, j)] = self.inner.contact_wire_displacement(&z, xj);
                    ms[(i, j)] = self.inner.messenger_displacement(&z, xj);
                }
                z[i] = 0.0;
            }
            (cw, ms)
        });
        Ok((
            PyArray2::from_owned_array(py, cw),
            PyArray2::from_owned_array(py, ms),
        ))
    }

    /// Static stiffness of the contact wire at positions `x` (m), N/m
    /// (`pancat stiffness`).
    fn static_stiffness<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray1<'py, f64>,
    ) -> Bound<'py, PyArray1<f64>> {
        let x = x.as_array().to_vec();
        let k: Vec<f64> = py.detach(|| x.iter().map(|&v| self.inner.static_stiffness(v)).collect());
        PyArray1::from_vec(py, k)
    }

    fn __repr__(&self) -> String {
        format!(
            "<pancat.Modes: {} kept modes of a {} m catenary, M = {}>",
            self.inner.n_modes(),
            self.inner.catenary().length(),
            self.inner.catenary().sine_terms()
        )
    }
}

fn spring(auto: bool, value: Option<f64>) -> CatenarySpring {
    match (auto, value) {
        (true, _) => CatenarySpring::Auto,
        (false, Some(k)) => CatenarySpring::Value(k),
        (false, None) => CatenarySpring::None,
    }
}

/// The frequency response of a pantograph or system description (JSON
/// text) at `frequencies_hz`: the report (`pancat freq --json`) as JSON
/// text, the full transfer matrices (len(f) × outputs × inputs, complex)
/// and the poles (complex).
#[pyfunction]
#[pyo3(signature = (description_json, frequencies_hz, spring_auto=false, spring=None, open_loop=false))]
#[allow(clippy::type_complexity)]
fn freq<'py>(
    py: Python<'py>,
    description_json: &str,
    frequencies_hz: Vec<f64>,
    spring_auto: bool,
    spring: Option<f64>,
    open_loop: bool,
) -> PyResult<(
    String,
    Bound<'py, PyArray3<Complex64>>,
    Bound<'py, PyArray1<Complex64>>,
)> {
    let kind = self::spring(spring_auto, spring);
    let (report, transfer) = py
        .detach(|| {
            let source = LinearSource::from_json(description_json)?;
            let (report, model) = freq_report(
                &source,
                kind,
                &Frequencies::List(frequencies_hz.clone()),
                open_loop,
            )?;
            let (p, m) = (model.c.nrows(), model.b.ncols());
            let mut t = Array3::<Complex64>::zeros((frequencies_hz.len(), p, m));
            for (k, &f) in frequencies_hz.iter().enumerate() {
                let g = model.transfer_at(f)?;
                for i in 0..p {
                    for j in 0..m {
                        t[(k, i, j)] = g[(i, j)];
                    }
                }
            }
            Ok::<_, pancat_sim::SimError>((report, t))
        })
        .map_err(value_error)?;
    let poles: Vec<Complex64> = report
        .poles
        .iter()
        .map(|p| Complex64::new(p.re, p.im))
        .collect();
    Ok((
        to_json(&report)?,
        PyArray3::from_owned_array(py, transfer),
        PyArray1::from_vec(py, poles),
    ))
}

/// The linear model of a pantograph or system description (JSON text):
/// A, B, C, D and the names of the states, inputs and outputs.
#[pyfunction]
#[pyo3(signature = (description_json, spring_auto=false, spring=None, open_loop=false))]
#[allow(clippy::type_complexity)]
fn linear<'py>(
    py: Python<'py>,
    description_json: &str,
    spring_auto: bool,
    spring: Option<f64>,
    open_loop: bool,
) -> PyResult<(
    [Bound<'py, PyArray2<f64>>; 4],
    Vec<String>,
    Vec<String>,
    Vec<String>,
    Option<f64>,
)> {
    let kind = self::spring(spring_auto, spring);
    let (model, k) = py
        .detach(|| {
            let source = LinearSource::from_json(description_json)?;
            let (k, _) = source.catenary_spring(kind)?;
            source.model(k, open_loop).map(|m| (m, k))
        })
        .map_err(value_error)?;
    Ok((
        [
            model.a.to_pyarray(py),
            model.b.to_pyarray(py),
            model.c.to_pyarray(py),
            model.d.to_pyarray(py),
        ],
        model.state_names.clone(),
        model.input_names(),
        model.output_names(),
        k,
    ))
}
