//! The screening and correction stage: each magnet force's best candidates of the search folded
//! on the cheap screening setting ([`screen_setting`](super::screen_setting)) and corrected by
//! what they folded; and the check that the screened candidates verified fit as they screened.
use serde::Serialize;

use super::evolve::{Candidate, Scored};
use super::folder::{planned_folds, Folded, Folder, Simulator};
use super::searched::best_per_layout;
use super::{DesignError, ForceScreened, Stage};

/// The screening and correction stage: each force's best candidates folded on the screening
/// setting and corrected by what they folded; returns every force's screened designs, best
/// first, and a summary of each.
///
/// Each force is screened on its own, and only the force of the best screened design is verified
/// (near-ties: see [`verification_picks`](super::verification::verification_picks)): the fold table misjudges chains of one force against
/// another's (it ranked P better at 1 N, whose folds then missed the targets by more). A force
/// the table puts far behind is not screened at all.
pub(super) fn screen_and_correct(
    folder: &mut Folder,
    ranked_per_force: &[Vec<Scored>],
    screen_model: Simulator,
) -> Result<(Vec<Vec<Folded>>, Vec<ForceScreened>), DesignError> {
    let cfg = folder.search.cfg;
    let table_misfits: Vec<f64> = ranked_per_force.iter().map(|r| r[0].misfit).collect();
    let table_best = table_misfits.iter().copied().fold(f64::INFINITY, f64::min);
    // Each force's picks, if it is worth screening.
    let picks_per_force: Vec<Option<Vec<(Candidate, f64)>>> = ranked_per_force
        .iter()
        .zip(&table_misfits)
        .map(|(ranked, &table_misfit)| {
            (table_misfit <= table_best * (1.0 + cfg.force_screen_margin))
                .then(|| best_per_layout(ranked, cfg.screen_candidates))
        })
        .collect();
    let rounds = (cfg.refine_rounds, cfg.refine_breadth);
    let planned = picks_per_force
        .iter()
        .flatten()
        .map(|picks| planned_folds(picks.len(), rounds.0, rounds.1))
        .sum();
    let forces = cfg.magnet_forces_n.len();
    (folder.progress).begin(Stage::Screening, planned, forces, screen_model.sim);
    let mut per_force = Vec::new();
    let mut forces_screened = Vec::new();
    for (index, ((picks, &table_misfit), &magnet_force_n)) in picks_per_force
        .into_iter()
        .zip(&table_misfits)
        .zip(&cfg.magnet_forces_n)
        .enumerate()
    {
        let worth_screening = picks.is_some();
        let folded = if let Some(picks) = picks {
            folder.progress.at_force(index, magnet_force_n);
            let attempted = picks.len();
            let mut folded = folder.fold_all(picks, screen_model)?;
            folder.refine(&mut folded, attempted, screen_model, rounds)?;
            folded.dedup_by(|a, b| a.candidate == b.candidate);
            folded
        } else {
            Vec::new()
        };
        let best = folded.first();
        forces_screened.push(ForceScreened {
            magnet_force_n,
            table_misfit,
            screened: worth_screening,
            cells: best.map(|f| f.candidate.log_c.len()),
            misfit: best.map(|f| f.misfit(cfg)),
            hausdorff_pitch: best.map(|f| f.verified.score.hausdorff_pitch),
            iou: best.map(|f| f.verified.score.iou),
        });
        per_force.push(folded);
    }
    Ok((per_force, forces_screened))
}

/// Hausdorff distance (pitches) by which a screened candidate may verify worse than it screened
/// before the report warns that screening and verification disagree: beyond the screening's
/// measured error, which moves a fit by a tenth of a pitch or two.
pub const SCREENING_DISAGREEMENT_PITCH: f64 = 0.5;

/// A screened candidate's fit on the screening setting and in the verification.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ScreeningCheck {
    pub screened_hausdorff_pitch: f64,
    pub verified_hausdorff_pitch: f64,
}
