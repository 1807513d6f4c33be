//! design.json for the page, the library's report as `softfold design` writes it.
use softfold::design::report::DesignReport;
use softfold::design::{DesignConfig, DesignRun};
use softfold::shape::Target;
use softfold::sim::Backend;

use super::error::ApiError;

/// design.json of `run` as JSON, named `name` (the target as the user knows it), with no
/// robustness copies (the page asks for none).
pub fn design_json(
    run: &DesignRun,
    target: &Target,
    name: &str,
    cfg: &DesignConfig,
    backend: Backend,
    total_s: f64,
) -> Result<serde_json::Value, ApiError> {
    let internal = |e: String| ApiError::Internal(format!("cannot build design.json: {e}"));
    let report = DesignReport::new(run, target, cfg, backend, None, (0.0, total_s))
        .map_err(|e| internal(e.to_string()))?;
    let mut value = serde_json::to_value(&report).map_err(|e| internal(e.to_string()))?;
    value["target"]["name"] = name.into();
    Ok(value)
}
