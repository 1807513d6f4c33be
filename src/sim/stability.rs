//! The checks that stop a fold gone wrong, naming the cell: non-finite state, a body faster than
//! its substep allows, a torn hinge, a collapsed or burst cell.
use super::chain::{ChainModel, Vec2};
use super::measure;
use super::SimError;

/// Area ratios outside this band mean a collapsed or burst cell.
const AREA_RATIO_BAND: (f64, f64) = (0.5, 1.5);

/// Stops a run that has gone wrong, naming the cell: non-finite state, a body that moves more than
/// its radius in one substep, a torn hinge, or a collapsed or burst cell.
pub(crate) fn check_stability(
    model: &ChainModel,
    step: usize,
    positions: &[Vec2],
    velocities: &[Vec2],
) -> Result<(), SimError> {
    let unstable = |cell: usize, reason: String| Err(SimError::Unstable { step, cell, reason });
    if let Some(b) = (0..positions.len()).find(|&b| {
        !(positions[b].iter().all(|x| x.is_finite()) && velocities[b].iter().all(|x| x.is_finite()))
    }) {
        return unstable(
            b / model.n,
            "a membrane body's position or velocity is not a number".into(),
        );
    }
    let step_limit = model.body_radius / model.cfg.substep_dt();
    if let Some(b) = (0..velocities.len()).find(|&b| velocities[b].norm() > step_limit) {
        return unstable(
            b / model.n,
            format!(
                "a membrane body moves faster ({:.3} m/s) than one body radius per substep",
                velocities[b].norm()
            ),
        );
    }
    let (gap, cell) = measure::widest_hinge_gap(model, positions);
    if gap > model.body_radius {
        return unstable(
            cell,
            format!(
                "a hinge is torn open by {gap:.4} m, more than a body radius ({:.4} m)",
                model.body_radius
            ),
        );
    }
    for (cell, ratio) in measure::area_ratios(model, positions)
        .into_iter()
        .enumerate()
    {
        if !(AREA_RATIO_BAND.0..=AREA_RATIO_BAND.1).contains(&ratio) {
            return unstable(
                cell,
                format!(
                    "area ratio {ratio:.3} is outside [{}, {}]",
                    AREA_RATIO_BAND.0, AREA_RATIO_BAND.1
                ),
            );
        }
    }
    Ok(())
}

/// The cell of the fastest membrane body.
pub(crate) fn fastest_cell(model: &ChainModel, velocities: &[Vec2]) -> usize {
    let fastest = (0..velocities.len())
        .max_by(|&a, &b| velocities[a].norm().total_cmp(&velocities[b].norm()));
    fastest.unwrap_or(0) / model.n
}
