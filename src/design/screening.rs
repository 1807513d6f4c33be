//! The screening and correction stage: each magnet force's best candidates of the search folded
//! on the cheap screening setting ([`screen_setting`](super::screen_setting)) and corrected by
//! what they folded; and the check that the screened candidates verified fit as they screened.
use serde::Serialize;

use super::evolve::{Candidate, Scored};
use super::folder::{planned_folds, Folded, Folder, Simulators};
use super::searched::best_per_layout;
use super::{DesignConfig, DesignError, ForceScreened, ScreenSkip, Stage};

/// The screening and correction stage: each force's best candidates folded on its screening
/// setting and corrected by what they folded; returns every force's screened designs, best
/// first, and a summary of each.
///
/// Each force is screened on its own, and only the force of the best screened design is verified
/// (near-ties: see [`verification_picks`](super::verification::verification_picks)): the fold table misjudges chains of one force against
/// another's (it ranked P better at 1 N, whose folds then missed the targets by more). A force
/// the table puts far behind is not screened at all, and a fallback force
/// ([`DesignConfig::fallback_forces`]) only when the best design screened at the others
/// [falls short](falls_short).
pub(super) fn screen_and_correct(
    folder: &mut Folder,
    ranked_per_force: &[Vec<Scored>],
    screen_models: Simulators,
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
    let planned_of = |picks: &Vec<(Candidate, f64)>| planned_folds(picks.len(), rounds.0, rounds.1);
    let planned = picks_per_force.iter().flatten().map(planned_of).sum();
    let forces = cfg.forces_searched();
    let base = cfg.base_forces().len();
    (folder.progress).begin(
        Stage::Screening,
        planned,
        forces.len(),
        screen_models.0[0].sim,
    );
    let mut per_force: Vec<Vec<Folded>> = Vec::new();
    let mut forces_screened = Vec::new();
    for (index, ((picks, &table_misfit), magnet_force_n)) in picks_per_force
        .into_iter()
        .zip(&table_misfits)
        .zip(forces)
        .enumerate()
    {
        let fallback = index >= base;
        let (picks, skipped) = match picks {
            Some(picks) if fallback && !falls_short(&per_force, cfg) => {
                folder.progress.drop_planned(planned_of(&picks));
                (None, Some(ScreenSkip::NotNeeded))
            }
            Some(picks) => (Some(picks), None),
            None => (None, Some(ScreenSkip::FarBehind)),
        };
        let folded = if let Some(picks) = picks {
            folder.progress.at_force(index, magnet_force_n);
            let attempted = picks.len();
            let mut folded = folder.fold_all(picks, screen_models)?;
            folder.refine(&mut folded, attempted, screen_models, rounds)?;
            folded.dedup_by(|a, b| a.candidate == b.candidate);
            folded
        } else {
            Vec::new()
        };
        let best = folded.first();
        forces_screened.push(ForceScreened {
            magnet_force_n,
            fallback,
            table_misfit,
            screened: skipped.is_none(),
            skipped,
            cells: best.map(|f| f.candidate.log_c.len()),
            misfit: best.map(|f| f.misfit(cfg)),
            hausdorff_pitch: best.map(|f| f.verified.score.hausdorff_pitch),
            iou: best.map(|f| f.verified.score.iou),
        });
        per_force.push(folded);
    }
    Ok((per_force, forces_screened))
}

/// Whether the best design screened so far, of every force's in `per_force` (each best first),
/// falls short of what the design asks: none folded, it misses a tolerance as screened, or the
/// fold table expects fewer than [`DesignConfig::target_success`] of its copies within both.
fn falls_short(per_force: &[Vec<Folded>], cfg: &DesignConfig) -> bool {
    let best = per_force
        .iter()
        .filter_map(|folds| folds.first())
        .min_by(|a, b| a.rank(cfg, b));
    best.is_none_or(|f| {
        let score = &f.verified.score;
        let success = f.success.as_ref().map(|e| e.fraction);
        cfg.falls_short((score.hausdorff_pitch, score.iou), success)
    })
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
