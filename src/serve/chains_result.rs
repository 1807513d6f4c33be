//! The result of a design of several chains for the page: design.json as `softfold design
//! --chains K` writes it, its warnings in words, every chain's SEQ.json, and the two pictures of
//! `softfold::design::chains::pictures` (the overlay, chains coloured and numbered; the plan,
//! where each chain goes with its first cell marked), and every chain's fold into its place
//! frame by frame (fold.gif's frames).
use softfold::design::chains::pictures::{assembly_frame_svgs, assembly_svgs};
use softfold::design::chains::report::AssemblyReport;
use softfold::design::chains::Assembly;
use softfold::design::DesignConfig;
use softfold::sim::{Backend, Sequence};

use super::error::ApiError;
use super::legend::chains_legend;
use super::target_input::NamedTarget;
use super::warnings::assembly_warnings;

/// Width of the overlay and the plan, px.
const PICTURE_WIDTH_PX: u32 = 480;

/// The page's result of `assembly`, designed for `target` with `cfg` and verified on `backend`.
pub fn chains_result(
    assembly: &Assembly,
    target: &NamedTarget,
    cfg: &DesignConfig,
    backend: Backend,
) -> Result<serde_json::Value, ApiError> {
    let internal = |e: &dyn std::fmt::Display| {
        ApiError::Internal(format!("cannot build the design of several chains: {e}"))
    };
    let shapes = &target.shapes;
    let report = AssemblyReport::new(assembly, shapes, cfg, backend).map_err(|e| internal(&e))?;
    let mut design = serde_json::to_value(&report).map_err(|e| internal(&e))?;
    target.rename_all(&mut design);
    let [overlay, plan] =
        assembly_svgs(assembly, shapes, PICTURE_WIDTH_PX).map_err(|e| internal(&e))?;
    let frames =
        assembly_frame_svgs(assembly, shapes, PICTURE_WIDTH_PX).map_err(|e| internal(&e))?;
    let mut warnings = assembly_warnings(assembly, shapes);
    for w in &mut warnings {
        w.text = target.renamed(&w.text);
    }
    let marked = warnings.iter().any(|w| !w.marks.is_empty());
    let sequences: Vec<&Sequence> = assembly
        .chains
        .iter()
        .map(|c| c.chain.fold.sequence())
        .collect();
    Ok(serde_json::json!({
        "design": design,
        "warnings": warnings,
        "sequences": sequences,
        "overlay_svg": overlay,
        "assembly_svg": plan,
        "frames_svg": frames,
        "legend": chains_legend(assembly, marked),
    }))
}
