//! `rlscript._rlscript`: the native half of the Python package, and the only place that
//! calls the Rust core.
//!
//! Takes paths, texts and plain Python values; gives plain values (numbers, lists, strings
//! of JSON that the Python half reads) and raises `ScenarioError` with the rendered
//! diagnostics. The dynamics, the optimum, training, the reports and the pictures are all
//! the core's: this file only converts. Training, solving and evaluating release the GIL.

use std::cell::RefCell;
use std::path::Path;

use pyo3::create_exception;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use rlscript::internal::diagnostic::json::{CheckJson, FileJson};
use rlscript::internal::overrides::{self, Overrides};
use rlscript::internal::plan::{self, Policy, Sweeps};
use rlscript::internal::{render, report, sim};
use rlscript::{Diagnostics, Limits, LoadError, Loaded, Parallelism, Style};

create_exception!(
    _rlscript,
    ScenarioError,
    pyo3::exceptions::PyValueError,
    "A scenario that cannot be loaded or run: the message is the rendered diagnostic, \
     `diagnostics` the same as a list of dicts (the JSON of `rlscript check --format json`)."
);

/// The name a scenario given as text has in diagnostics.
const TEXT_NAME: &str = "<text>";

/// A loaded scenario: the checked scenario and its compiled model.
#[pyclass(frozen, module = "rlscript._rlscript")]
struct Model {
    loaded: Loaded,
    /// The file's name as given, or [`TEXT_NAME`].
    file: String,
}

/// `ScenarioError` with `message`, and the diagnostics of `files` as its `diagnostics`.
fn scenario_error(py: Python<'_>, message: String, files: Vec<FileJson>) -> PyErr {
    let all = FileJson {
        file: String::new(),
        valid: false,
        diagnostics: files.into_iter().flat_map(|f| f.diagnostics).collect(),
        not_shown: 0,
    };
    let json = CheckJson::new(vec![all]).to_json();
    let err = ScenarioError::new_err(message);
    let attached = py
        .import("json")
        .and_then(|module| module.call_method1("loads", (json,)))
        .and_then(|doc| doc.get_item("files")?.get_item(0)?.get_item("diagnostics"))
        .and_then(|list| err.value(py).setattr("diagnostics", list));
    // Only a broken interpreter fails here; then that failure is the error to see.
    match attached {
        Ok(()) => err,
        Err(broken) => broken,
    }
}

fn load_error(py: Python<'_>, error: &LoadError, file: &str) -> PyErr {
    match error {
        LoadError::Invalid(d) => invalid(py, std::slice::from_ref(d)),
        // `Io`, and whatever else a file that is not invalid can fail with.
        _ => scenario_error(
            py,
            format!("error: {error}"),
            vec![FileJson::unreadable(file, &error.to_string())],
        ),
    }
}

fn invalid(py: Python<'_>, diagnostics: &[Diagnostics]) -> PyErr {
    let message: Vec<String> = diagnostics.iter().map(|d| d.render(Style::Plain)).collect();
    let files = diagnostics.iter().map(FileJson::new).collect();
    // A traceback ends with the message: no blank lines after the help.
    scenario_error(py, message.join("").trim_end().to_owned(), files)
}

/// The limits of the command line's `--max-*` flags, by their Python names.
fn limits_from(options: Option<&Bound<'_, PyDict>>) -> PyResult<Limits> {
    let mut limits = Limits::default();
    let Some(options) = options else {
        return Ok(limits);
    };
    for (key, value) in options.iter() {
        let name: String = key.extract()?;
        let n: u64 = value.extract()?;
        match name.as_str() {
            "max_cells" => limits.max_cells = usize::try_from(n).unwrap_or(usize::MAX),
            "max_steps" => limits.max_steps = n,
            "max_episodes" => limits.max_episodes = n,
            "max_sweeps" => limits.max_sweeps = n,
            "max_input_bytes" => limits.max_input_bytes = n,
            "max_state_sweeps" => limits.max_state_sweeps = n,
            "max_memory" => limits.max_memory = n,
            _ => {
                return Err(PyTypeError::new_err(format!(
                    "unknown limit `{name}`: the limits are `max_cells`, `max_steps`, \
                     `max_episodes`, `max_sweeps`, `max_input_bytes`, `max_state_sweeps` \
                     and `max_memory`"
                )));
            }
        }
    }
    Ok(limits)
}

/// The limits as `limits_from` reads them back.
fn limits_dict<'py>(py: Python<'py>, limits: &Limits) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("max_cells", limits.max_cells)?;
    out.set_item("max_steps", limits.max_steps)?;
    out.set_item("max_episodes", limits.max_episodes)?;
    out.set_item("max_sweeps", limits.max_sweeps)?;
    out.set_item("max_input_bytes", limits.max_input_bytes)?;
    out.set_item("max_state_sweeps", limits.max_state_sweeps)?;
    out.set_item("max_memory", limits.max_memory)?;
    Ok(out)
}

/// Load a scenario from its text under a file's name: how a pickled model comes back.
#[pyfunction]
#[pyo3(signature = (text, file, limits=None))]
fn load_source(
    py: Python<'_>,
    text: &str,
    file: &str,
    limits: Option<&Bound<'_, PyDict>>,
) -> PyResult<Model> {
    let limits = limits_from(limits)?;
    let result = py.detach(|| rlscript::load_str(text, file, limits));
    result
        .map(|loaded| Model {
            loaded,
            file: file.to_owned(),
        })
        .map_err(|e| load_error(py, &e, file))
}

/// Load a scenario file.
#[pyfunction]
#[pyo3(signature = (path, limits=None))]
fn load_path(py: Python<'_>, path: &str, limits: Option<&Bound<'_, PyDict>>) -> PyResult<Model> {
    let limits = limits_from(limits)?;
    let result = py.detach(|| rlscript::load_path(Path::new(path), limits));
    result
        .map(|loaded| Model {
            loaded,
            file: path.to_owned(),
        })
        .map_err(|e| load_error(py, &e, path))
}

/// Load a scenario from its text.
#[pyfunction]
#[pyo3(signature = (text, limits=None))]
fn load_text(py: Python<'_>, text: &str, limits: Option<&Bound<'_, PyDict>>) -> PyResult<Model> {
    load_source(py, text, TEXT_NAME, limits)
}

/// The diagnostics of a file or text as `rlscript check --format json` gives them.
#[pyfunction]
#[pyo3(signature = (path=None, text=None))]
fn check_json(py: Python<'_>, path: Option<&str>, text: Option<&str>) -> String {
    let file = py.detach(|| match (path, text) {
        (Some(path), _) => match rlscript::load_path(Path::new(path), Limits::default()) {
            Ok(loaded) => FileJson::new(&loaded.warnings),
            Err(LoadError::Invalid(d)) => FileJson::new(&d),
            Err(e) => FileJson::unreadable(path, &e.to_string()),
        },
        (None, text) => {
            match rlscript::load_str(text.unwrap_or(""), TEXT_NAME, Limits::default()) {
                Ok(loaded) => FileJson::new(&loaded.warnings),
                Err(LoadError::Invalid(d)) => FileJson::new(&d),
                Err(e) => FileJson::unreadable(TEXT_NAME, &e.to_string()),
            }
        }
    });
    CheckJson::new(vec![file]).to_json()
}

/// A policy from Python: one action index per state, negative for none.
fn policy_from(model: &Model, actions: Vec<i64>) -> PyResult<Vec<Option<usize>>> {
    let mdp = &model.loaded.mdp;
    if actions.len() != mdp.n_states {
        return Err(PyValueError::new_err(format!(
            "the policy has {} entries, the scenario {} states",
            actions.len(),
            mdp.n_states
        )));
    }
    actions
        .into_iter()
        .map(|a| match usize::try_from(a) {
            Err(_) => Ok(None),
            Ok(a) if a < mdp.n_actions => Ok(Some(a)),
            Ok(a) => Err(PyValueError::new_err(format!(
                "action {a} is not one of the scenario's {} actions",
                mdp.n_actions
            ))),
        })
        .collect()
}

/// `None` for a value that is not finite, which Python reads as missing.
fn finite(x: Option<f64>) -> Option<f64> {
    x.filter(|x| x.is_finite())
}

#[pymethods]
impl Model {
    /// Pickled as its text, name and limits (copies and worker processes load it again).
    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, (String, String, Bound<'py, PyDict>))> {
        let load = py.import("rlscript._rlscript")?.getattr("load_source")?;
        let source = self.loaded.warnings.source.clone();
        Ok((
            load,
            (
                source,
                self.file.clone(),
                limits_dict(py, &self.loaded.limits)?,
            ),
        ))
    }
    #[getter]
    fn file(&self) -> &str {
        &self.file
    }
    #[getter]
    fn name(&self) -> &str {
        &self.loaded.scenario.name
    }
    #[getter]
    fn rows(&self) -> usize {
        self.loaded.mdp.rows
    }
    #[getter]
    fn cols(&self) -> usize {
        self.loaded.mdp.cols
    }
    #[getter]
    fn n_states(&self) -> usize {
        self.loaded.mdp.n_states
    }
    #[getter]
    fn n_actions(&self) -> usize {
        self.loaded.mdp.n_actions
    }
    #[getter]
    fn actions(&self) -> Vec<&'static str> {
        self.loaded.mdp.actions.iter().map(|a| a.name()).collect()
    }
    #[getter]
    fn discount(&self) -> f64 {
        self.loaded.mdp.discount
    }
    #[getter]
    fn episode_limit(&self) -> Option<u64> {
        self.loaded.mdp.episode_limit
    }
    /// The limits it was loaded under, by their Python names.
    #[getter]
    fn limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        limits_dict(py, &self.loaded.limits)
    }
    /// The warnings of the file, rendered (empty when there are none).
    #[getter]
    fn warnings(&self) -> String {
        let w = &self.loaded.warnings;
        if w.items.is_empty() {
            String::new()
        } else {
            w.render(Style::Plain)
        }
    }
    /// The probability of starting in each state.
    fn start_distribution(&self) -> Vec<f64> {
        sim::start_distribution(&self.loaded.mdp)
    }
    /// Per state, the allowed actions as a bit mask (bit `a` for action `a`).
    fn allowed(&self) -> Vec<u16> {
        self.loaded.mdp.allowed.clone()
    }
    /// The start state that the uniform `u` picks.
    fn start(&self, u: f64) -> usize {
        sim::start(&self.loaded.mdp, u)
    }
    /// One step from `state` with `action`: the outcome that `u` picks; `draw` gives more
    /// uniforms when the reward is stochastic. `(next, reward, prob, terminated, success)`.
    fn step(
        &self,
        state: usize,
        action: usize,
        u: f64,
        draw: &Bound<'_, PyAny>,
    ) -> PyResult<(usize, f64, f64, bool, bool)> {
        let mdp = &self.loaded.mdp;
        if state >= mdp.n_states {
            return Err(PyValueError::new_err(format!(
                "state {state} is not one of the scenario's {} states",
                mdp.n_states
            )));
        }
        let failed: RefCell<Option<PyErr>> = RefCell::new(None);
        let t = sim::step(mdp, state, action, u, || {
            match draw.call0().and_then(|v| v.extract::<f64>()) {
                Ok(v) => v,
                Err(e) => {
                    failed.borrow_mut().get_or_insert(e);
                    0.0
                }
            }
        });
        match failed.into_inner() {
            Some(e) => Err(e),
            None => Ok((t.next, t.reward, t.prob, t.terminated, t.success)),
        }
    }
    /// The model as `rlscript export` writes it (Gymnasium's `P` layout).
    fn export_json(&self) -> String {
        render::export::export_json(&self.loaded.scenario, &self.loaded.mdp)
    }
    /// The map with the agent, as text with ANSI colours.
    #[pyo3(signature = (agent, last_action=None))]
    fn ansi(&self, agent: usize, last_action: Option<usize>) -> String {
        render::frame::ansi(&self.loaded.scenario, agent, last_action)
    }
    /// The map with the agent as `(height, width, rgb bytes)`.
    fn rgb<'py>(&self, py: Python<'py>, agent: usize) -> (usize, usize, Bound<'py, PyBytes>) {
        let image = render::frame::rgb(&self.loaded.scenario, agent);
        (image.height, image.width, PyBytes::new(py, &image.pixels))
    }
    /// Value iteration: `(v, q, policy, iterations, converged)`, `q` flat row-major and
    /// `-1` where the policy has no action. Infinite values stay infinite.
    #[pyo3(signature = (discount=None, iterations=None))]
    #[allow(clippy::type_complexity)]
    fn solve(
        &self,
        py: Python<'_>,
        discount: Option<f64>,
        iterations: Option<u64>,
    ) -> PyResult<(Vec<f64>, Vec<f64>, Vec<i64>, u64, bool)> {
        let l = &self.loaded;
        let discount = discount.unwrap_or(l.mdp.discount);
        if !(0.0..=1.0).contains(&discount) {
            return Err(PyValueError::new_err(format!(
                "`discount` must be between 0 and 1, not {discount}"
            )));
        }
        let cap = l.limits.sweep_cap(l.mdp.n_states);
        if let Some(k) = iterations.filter(|&k| k > cap) {
            return Err(PyValueError::new_err(format!(
                "`iterations={k}` is more than the limit of {cap} sweeps on {} states",
                l.mdp.n_states
            )));
        }
        let sweeps = iterations.map_or(
            Sweeps {
                max_sweeps: cap,
                ..Sweeps::default()
            },
            Sweeps::exactly,
        );
        let s = py.detach(|| plan::value_iteration(&l.mdp, discount, sweeps));
        let policy = s
            .policy
            .iter()
            .map(|a| a.map_or(-1, |a| i64::try_from(a).unwrap_or(-1)))
            .collect();
        Ok((s.v, s.q, policy, s.iterations, s.converged))
    }
    /// The exact evaluation of a policy, and of the optimum, as a dict.
    fn evaluate<'py>(&self, py: Python<'py>, policy: Vec<i64>) -> PyResult<Bound<'py, PyDict>> {
        let policy = policy_from(self, policy)?;
        let l = &self.loaded;
        let (e, optimal) = py.detach(|| {
            let work = l.limits.max_state_sweeps;
            let e =
                plan::evaluate_within(&l.mdp, l.mdp.discount, Policy::Deterministic(&policy), work);
            (e, l.solve(&report::SolveOptions::default()))
        });
        // The defaults cannot be refused (the checker took the scenario's discount).
        let optimal = optimal
            .map_err(|err| pyo3::exceptions::PyValueError::new_err(err.to_string()))?
            .evaluation;
        let got = e.return_in_episode();
        let best = optimal.return_in_episode();
        let out = PyDict::new(py);
        out.set_item("success_probability", e.success_in_episode())?;
        out.set_item("expected_return", finite(got))?;
        out.set_item("expected_length", finite(report::episode_length(&e)))?;
        out.set_item("optimal_success_probability", optimal.success_in_episode())?;
        out.set_item("optimal_return", finite(best))?;
        let gap = got.zip(best).map(|(got, best)| best - got);
        out.set_item("gap_to_optimum", finite(gap))?;
        out.set_item("converged", e.converged && optimal.converged)?;
        Ok(out)
    }
    /// Train the learners (with `rlscript run`'s overrides) and return the report as the
    /// JSON of `rlscript run --format json`.
    #[pyo3(signature = (seed=None, episodes=None, runs=None, learner=None))]
    fn run_json(
        &self,
        py: Python<'_>,
        seed: Option<u64>,
        episodes: Option<u64>,
        runs: Option<u64>,
        learner: Option<Vec<String>>,
    ) -> PyResult<String> {
        let wanted = Overrides {
            seed,
            episodes,
            runs,
            set: Vec::new(),
            learners: learner.unwrap_or_default(),
        };
        let limits = self.loaded.limits;
        let loaded = self.loaded.clone();
        let result = py.detach(move || {
            overrides::apply(loaded, &wanted, limits).map(|applied| {
                let l = applied.loaded;
                let report = l.run(&report::TrainOptions::new(Parallelism::Auto));
                render::json::run_json(&l.scenario, &l.mdp, &l.warnings.source, &report)
            })
        });
        result.map_err(|d| invalid(py, &d))
    }
}

#[pymodule]
fn _rlscript(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("ScenarioError", m.py().get_type::<ScenarioError>())?;
    m.add_class::<Model>()?;
    m.add_function(wrap_pyfunction!(load_path, m)?)?;
    m.add_function(wrap_pyfunction!(load_text, m)?)?;
    m.add_function(wrap_pyfunction!(load_source, m)?)?;
    m.add_function(wrap_pyfunction!(check_json, m)?)?;
    Ok(())
}
