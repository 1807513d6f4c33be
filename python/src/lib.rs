//! `softfold._softfold`: the library's design, prediction, fold, fold table and curvature
//! entropy for the pure-Python package `softfold` (python/softfold), which turns the JSON these
//! return into objects. Results are the library's own reports, the bytes the CLI writes, and
//! every error is a ValueError carrying the library's one-line message.
use std::path::Path;
use std::time::Instant;

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use softfold::characterize::{FoldModel, TABLE_SPREAD_FORCES_N};
use softfold::design::chains::copies::assembly_robustness;
use softfold::design::chains::refold::{ChainsToFold, FoldSettings};
use softfold::design::chains::report::AssemblyReport;
use softfold::design::chains::{design_chains, predict_chains, Assembly};
use softfold::design::job::DesignJob;
use softfold::design::predict::predict as predict_design;
use softfold::design::report::prediction_json;
use softfold::design::robustness::RobustnessConfig;
use softfold::design::{DesignConfig, DesignError, Reporter, SoftnessMode};
use softfold::output::pretty_json;
use softfold::shape::{
    builtin_listing, curvature_entropy, turning_angles, Shapes, MIN_BIN_WIDTH_DEG,
};
use softfold::sim::run::{planned_steps, simulate as fold_sequence, SimOverrides};
use softfold::sim::{Backend, Sequence};

mod interrupt;
mod table;

use interrupt::{run_interruptible, Progress};

/// Most worker threads a call may ask for, as `--jobs`.
const MAX_JOBS: usize = 256;
/// Progress reports of a fold: about one per percent of its planned steps.
const FOLD_REPORTS: usize = 100;

/// Any error of the library as a ValueError with its one-line message.
fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A name from Python as one of the library's enumerations (their JSON names).
fn parse_name<T: serde::de::DeserializeOwned>(what: &str, name: &str, names: &str) -> PyResult<T> {
    serde_json::from_value(serde_json::Value::String(name.to_string()))
        .map_err(|_| value_error(format!("{what} must be {names}, got {name:?}")))
}

fn backend(name: &str) -> PyResult<Backend> {
    parse_name("backend", name, "\"fast\" or \"rapier\"")
}

/// A thread pool of `jobs` threads (default: one per core).
fn pool(jobs: Option<usize>) -> PyResult<rayon::ThreadPool> {
    check_jobs(jobs)?;
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(jobs) = jobs {
        pool = pool.num_threads(jobs);
    }
    pool.build().map_err(value_error)
}

/// Refuses a count of worker threads out of range.
fn check_jobs(jobs: Option<usize>) -> PyResult<()> {
    match jobs {
        Some(jobs) if !(1..=MAX_JOBS).contains(&jobs) => Err(value_error(format!(
            "jobs must be from 1 to {MAX_JOBS}, got {jobs}"
        ))),
        _ => Ok(()),
    }
}

/// A target, loaded and checked: a built-in name, a file, a boolean image or points; a built-in
/// or a picture may be of several shapes (`EPFL`), designed a chain per shape at least.
#[pyclass(frozen, module = "softfold._softfold")]
struct Target {
    inner: Shapes,
}

impl Target {
    fn one(target: softfold::shape::Target) -> Self {
        Self {
            inner: Shapes::one(target),
        }
    }

    /// Its one shape, or every shape in one frame.
    fn whole(&self) -> &softfold::shape::Target {
        &self.inner.whole
    }

    /// Whether a design of it with at most `chains` chains is of several chains, as `softfold
    /// design` decides: a target of several shapes, or more than one chain asked for.
    fn several(&self, chains: usize) -> bool {
        !self.inner.is_single() || chains != 1
    }
}

#[pymethods]
impl Target {
    /// A built-in target by name, or a .png, .svg or .json polyline file; a picture of several
    /// shapes is split into them.
    #[staticmethod]
    fn load(spec: &str) -> PyResult<Self> {
        let inner = Shapes::load(spec).map_err(value_error)?;
        Ok(Self { inner })
    }

    /// A boolean image, `width` x `height`, row-major from the top row; a non-zero byte is the
    /// shape (of one shape or several).
    #[staticmethod]
    fn from_pixels(name: &str, width: usize, height: usize, pixels: &[u8]) -> PyResult<Self> {
        let bits: Vec<bool> = pixels.iter().map(|&p| p != 0).collect();
        let inner = Shapes::from_pixels(name, (width, height), &bits).map_err(value_error)?;
        Ok(Self { inner })
    }

    /// A polyline of (x, y) points, y up.
    #[staticmethod]
    fn from_points(name: &str, points: Vec<[f64; 2]>, closed: bool) -> PyResult<Self> {
        let inner =
            softfold::shape::Target::from_polyline(name, points, closed).map_err(value_error)?;
        Ok(Self::one(inner))
    }

    #[getter]
    fn name(&self) -> &str {
        self.whole().name()
    }

    /// Its separate shapes.
    #[getter]
    fn shapes(&self) -> usize {
        self.inner.parts.len()
    }
}

/// The design parameters of a call: `config` (JSON of design.json's `parameters`, any field,
/// the rest default) for `model`'s cells, with `cells`, `softness` and `seed` over it and the
/// defaults that depend on them written out, as `softfold design` takes them.
fn design_config(
    config: Option<&str>,
    model: Option<&str>,
    (cells, softness, seed): (Option<usize>, Option<&str>, Option<u64>),
) -> PyResult<DesignConfig> {
    let mut cfg = match config {
        Some(text) => DesignConfig::from_json(text)
            .map_err(|e| value_error(format!("not a design configuration: {e}")))?,
        None => DesignConfig::default(),
    };
    let softness = softness
        .map(|s| parse_name::<SoftnessMode>("softness", s, "\"continuous\" or \"presets\""))
        .transpose()?;
    if let Some(model) = model {
        cfg.sim = cfg
            .sim
            .with_model(parse_name("model", model, "\"paper\" or \"hardware\"")?);
    }
    Ok(cfg.overridden(cells, softness, seed).resolved())
}

/// Designs a chain for `target`, or at most `chains` chains (at least one per shape); returns
/// design.json as JSON.
#[pyfunction]
#[pyo3(signature = (target, *, config=None, model=None, cells=None, softness=None, seed=None, robustness=0, chains=1, backend="fast", jobs=None, progress=None))]
#[allow(clippy::too_many_arguments)]
fn design(
    py: Python<'_>,
    target: &Target,
    config: Option<&str>,
    model: Option<&str>,
    cells: Option<usize>,
    softness: Option<&str>,
    seed: Option<u64>,
    robustness: usize,
    chains: usize,
    backend: &str,
    jobs: Option<usize>,
    progress: Option<Py<PyAny>>,
) -> PyResult<String> {
    let started = Instant::now();
    let cfg = design_config(config, model, (cells, softness, seed))?;
    let backend = self::backend(backend)?;
    let job = DesignJob::new(cfg, robustness, backend).map_err(value_error)?;
    let pool = pool(jobs)?;
    if target.several(chains) {
        let several = Several {
            shapes: &target.inner,
            cfg: &job.cfg,
            chains,
            backend: Some(backend),
            copies: &job.robustness,
        };
        return several.run(py, &pool, progress);
    }
    let target = target.whole();
    let designed = run_interruptible(py, progress, |progress: &Progress| {
        let model = FoldModel::builtin_for(job.cfg.sim.model)?;
        let reporter = progress.reporter();
        let run = pool.install(|| job.design(target, model, &reporter))?;
        pool.install(|| job.perturb(run, target, &reporter))
    })?
    .map_err(value_error)?;
    job.report_json(&designed, target, started.elapsed().as_secs_f64())
        .map_err(value_error)
}

/// The fold table's best design of `target` (or of at most `chains` chains), without simulating:
/// prediction.json as JSON.
#[pyfunction]
#[pyo3(signature = (target, *, config=None, model=None, cells=None, softness=None, seed=None, chains=1, jobs=None, progress=None))]
#[allow(clippy::too_many_arguments)]
fn predict(
    py: Python<'_>,
    target: &Target,
    config: Option<&str>,
    model: Option<&str>,
    cells: Option<usize>,
    softness: Option<&str>,
    seed: Option<u64>,
    chains: usize,
    jobs: Option<usize>,
    progress: Option<Py<PyAny>>,
) -> PyResult<String> {
    let started = Instant::now();
    let cfg = design_config(config, model, (cells, softness, seed))?;
    cfg.validate().map_err(value_error)?;
    let pool = pool(jobs)?;
    if target.several(chains) {
        let several = Several {
            shapes: &target.inner,
            cfg: &cfg,
            chains,
            backend: None,
            copies: &RobustnessConfig::new(0, &cfg),
        };
        return several.run(py, &pool, progress);
    }
    let target = target.whole();
    let prediction = run_interruptible(py, progress, |progress: &Progress| {
        let model = FoldModel::builtin_for(cfg.sim.model)?;
        pool.install(|| predict_design(target, &cfg, model, &progress.reporter()))
    })?
    .map_err(value_error)?;
    prediction_json(&prediction, target, &cfg, started.elapsed().as_secs_f64()).map_err(value_error)
}

/// A design (or, without a backend, a prediction) of several chains, as `softfold design
/// --chains K` makes it.
struct Several<'a> {
    shapes: &'a Shapes,
    cfg: &'a DesignConfig,
    chains: usize,
    /// The verification's integrator; none for a prediction.
    backend: Option<Backend>,
    /// The assembly's fabricated copies to simulate (none when `copies` is 0).
    copies: &'a RobustnessConfig,
}

impl Several<'_> {
    /// design.json (or prediction.json) of the chains, as the command writes it.
    fn run(
        &self,
        py: Python<'_>,
        pool: &rayon::ThreadPool,
        progress: Option<Py<PyAny>>,
    ) -> PyResult<String> {
        // A prediction's report names no backend.
        let backend = self.backend.unwrap_or(Backend::Fast);
        let (assembly, copies) = run_interruptible(py, progress, |progress: &Progress| {
            let model = FoldModel::builtin_for(self.cfg.sim.model)?;
            let reporter = progress.reporter();
            let assembly = pool.install(|| self.assemble(model, &reporter))?;
            let designed = (&self.shapes.whole, self.cfg);
            let copies = pool.install(|| {
                assembly_robustness(&assembly, designed, backend, self.copies, &reporter)
            })?;
            Ok::<_, DesignError>((assembly, copies))
        })?
        .map_err(value_error)?;
        let report = AssemblyReport::new(&assembly, self.shapes, self.cfg, backend)
            .map_err(value_error)?
            .with_robustness(copies.as_ref());
        pretty_json(&report).map_err(value_error)
    }

    fn assemble(&self, model: &FoldModel, reporter: &Reporter) -> Result<Assembly, DesignError> {
        let (shapes, cfg, k) = (self.shapes, self.cfg, self.chains);
        match self.backend {
            Some(backend) => design_chains(shapes, cfg, k, model, backend, reporter),
            None => predict_chains(shapes, cfg, k, model, reporter),
        }
    }
}

/// The text of SEQ.json, design.json or prediction.json: the file at `input`, or `text`.
fn read_input(input: &str, text: Option<&str>) -> PyResult<String> {
    match text {
        Some(text) => Ok(text.to_string()),
        None => softfold::input::read_text(Path::new(input)).map_err(value_error),
    }
}

/// A sequence from SEQ.json, design.json or prediction.json: the file at `input`, or `text`
/// named `input`.
fn read_sequence(input: &str, text: Option<&str>) -> PyResult<Sequence> {
    let text = read_input(input, text)?;
    parse_sequence(input, &text)
}

fn parse_sequence(input: &str, text: &str) -> PyResult<Sequence> {
    Sequence::from_json(text).map_err(|e| value_error(format!("{input}: {e}")))
}

/// Every cell of a sequence (the text of SEQ.json, design.json or prediction.json) as
/// simulated: (magnet type, pressure constant N, softness m/N).
#[pyfunction]
fn resolved_cells(text: &str) -> PyResult<Vec<(String, f64, f64)>> {
    let cells = read_sequence("the sequence", Some(text))?
        .resolve()
        .map_err(value_error)?;
    Ok(cells
        .iter()
        .map(|c| {
            (
                format!("{:?}", c.cell_type),
                c.pressure_constant,
                c.softness_m_per_n,
            )
        })
        .collect())
}

/// Folds a sequence (SEQ.json, design.json or prediction.json: the file `input`, or `text`)
/// from the straight chain; returns result.json as JSON, whose `input` is `input`. A design of
/// several chains has every chain folded (on `jobs` threads), laid where the assembly lays it and
/// scored, as `softfold simulate design.json` writes it.
#[pyfunction]
#[pyo3(signature = (input, text=None, *, steps=None, membrane_bodies=None, substeps=None, until_settled=false, backend="fast", jobs=None, progress=None))]
#[allow(clippy::too_many_arguments)]
fn simulate(
    py: Python<'_>,
    input: &str,
    text: Option<&str>,
    steps: Option<usize>,
    membrane_bodies: Option<usize>,
    substeps: Option<usize>,
    until_settled: bool,
    backend: &str,
    jobs: Option<usize>,
    progress: Option<Py<PyAny>>,
) -> PyResult<String> {
    let text = read_input(input, text)?;
    let overrides = SimOverrides {
        fold_steps: steps,
        membrane_bodies,
        substeps,
        until_settled,
    };
    let chains = ChainsToFold::read(&text).map_err(|e| value_error(format!("{input}: {e}")))?;
    if let Some(chains) = chains {
        let settings = FoldSettings {
            overrides,
            backend: self::backend(backend)?,
            frames: None,
        };
        return simulate_chains(py, (input, chains), &settings, pool(jobs)?, progress);
    }
    let sequence = overrides.apply(parse_sequence(input, &text)?);
    let backend = self::backend(backend)?;
    check_jobs(jobs)?;
    let planned = planned_steps(&sequence.model().map_err(value_error)?);
    let every = (planned / FOLD_REPORTS).max(1);
    let folded = run_interruptible(py, progress, |progress: &Progress| {
        fold_sequence(
            sequence,
            backend,
            None,
            &mut progress.on_step("fold", every, planned),
        )
    })?
    .map_err(value_error)?;
    folded.report_json(Path::new(input)).map_err(value_error)
}

/// Every chain of a design of several chains folded on `pool`, as [`simulate`] folds them.
fn simulate_chains(
    py: Python<'_>,
    (input, chains): (&str, ChainsToFold),
    settings: &FoldSettings,
    pool: rayon::ThreadPool,
    progress: Option<Py<PyAny>>,
) -> PyResult<String> {
    let planned = chains
        .planned_steps(&settings.overrides)
        .map_err(value_error)?;
    let every = (planned / FOLD_REPORTS).max(1);
    let folded = run_interruptible(py, progress, |progress: &Progress| {
        let on_steps = progress.on_step("fold", every, planned);
        pool.install(|| chains.fold(settings, &on_steps))
    })?
    .map_err(value_error)?;
    folded.report_json(Path::new(input)).map_err(value_error)
}

/// The built-in targets: (name, description) pairs, those of several shapes (`EPFL`) last.
#[pyfunction]
fn targets() -> Vec<(&'static str, &'static str)> {
    builtin_listing()
}

/// Curvature entropy of cell centres: (bits, nats, turning angles in deg, [(bin centre deg,
/// count)]).
#[pyfunction]
#[pyo3(signature = (points, *, closed=false, bins_deg=5.0))]
#[allow(clippy::type_complexity)]
fn entropy(
    points: Vec<[f64; 2]>,
    closed: bool,
    bins_deg: f64,
) -> PyResult<(f64, f64, Vec<f64>, Vec<(f64, usize)>)> {
    if !(MIN_BIN_WIDTH_DEG..=360.0).contains(&bins_deg) {
        return Err(value_error(format!(
            "bins_deg must be in [{MIN_BIN_WIDTH_DEG:e}, 360], got {bins_deg:?}"
        )));
    }
    if points.iter().flatten().any(|v| !v.is_finite()) {
        return Err(value_error("coordinates must be finite numbers"));
    }
    let angles = turning_angles(&points, closed);
    let h = curvature_entropy(&angles, bins_deg.to_radians());
    Ok((
        h.bits,
        h.nats,
        angles.iter().map(|a| a.to_degrees()).collect(),
        h.bins
            .iter()
            .map(|&(k, count)| (k as f64 * bins_deg, count))
            .collect(),
    ))
}

#[pymodule]
fn _softfold(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("TABLE_FORCES_N", TABLE_SPREAD_FORCES_N.to_vec())?;
    m.add_class::<Target>()?;
    m.add_function(wrap_pyfunction!(design, m)?)?;
    m.add_function(wrap_pyfunction!(predict, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(resolved_cells, m)?)?;
    m.add_function(wrap_pyfunction!(targets, m)?)?;
    m.add_function(wrap_pyfunction!(entropy, m)?)?;
    m.add_function(wrap_pyfunction!(table::table_runs, m)?)?;
    m.add_function(wrap_pyfunction!(table::table_fold_at, m)?)?;
    m.add_function(wrap_pyfunction!(table::table_assemble, m)?)?;
    m.add_function(wrap_pyfunction!(table::table, m)?)?;
    Ok(())
}
