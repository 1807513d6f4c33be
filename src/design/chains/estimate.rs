//! The fold table's estimate of an assembly's success under the fabrication spread: every chain of
//! a copy drawn on its own (its own ChaCha8 stream of the seed, [`assembly_chain_stream`]: the
//! first chain's is a one-chain estimate's), predicted by the fold table as a one-chain design's
//! estimate predicts it ([`predicted_copies`]), laid where the assembly lays the chain (the rigid
//! fit of its centres, at the assembly's scale, to the chain's placed ones, as a simulated copy
//! is laid) and the union scored against the whole target; a union outside a tolerance is placed
//! anew as one rigid body by the placement search's finest round, as a one-chain copy is placed
//! anew. Chains laid without folding (pieces too short for three cells) stay where they lie. The
//! draws' release bends and damping are left to the simulated copies, as in a one-chain
//! estimate.
use rayon::prelude::*;

use crate::characterize::FoldModel;
use crate::shape::{disc_coverage, hausdorff, kabsch, Target};
use crate::sim::{Sequence, SimError};

use super::super::estimate::{predicted_copies, Judged, REPLACEMENT_ROUNDS};
use super::super::evolve::{Candidate, Search};
use super::super::robustness::CopyScores;
use super::super::spread::{
    assembly_chain_stream, draws, ASSEMBLY_ESTIMATE_STREAM, ESTIMATE_STREAM,
};
use super::super::{DesignConfig, DesignError};
use super::score::{union_placed_anew, Placed};
use super::{Chain, ChainFold};

/// The fold table's estimate of how many of `cfg.estimate_samples` copies of the assembly of
/// `chains`, each where it is placed (at `scale` target units per simulation metre, errors in
/// `pitch` target units), meet both tolerances against `whole`.
pub(super) fn assembly_estimate(
    chains: &[(&Chain, &Placed)],
    (scale, pitch): (f64, f64),
    (whole, cfg): (&Target, &DesignConfig),
    model: &FoldModel,
) -> Result<CopyScores, DesignError> {
    let samples = cfg.estimate_samples;
    let laid: Vec<Vec<Vec<[f64; 2]>>> = chains
        .iter()
        .enumerate()
        .map(|(k, &(chain, placed))| chain_copies((chain, placed), k, scale, model, samples))
        .collect::<Result<_, _>>()?;
    let centreline = whole.centreline_polylines();
    let radius = chains.first().map_or(0.0, |(_, placed)| placed.radius);
    let scores: Vec<Option<(f64, f64)>> = (0..samples)
        .into_par_iter()
        .map(|copy| {
            let centres: Vec<[f64; 2]> = chains
                .iter()
                .zip(&laid)
                .flat_map(|((_, placed), copies)| copies.get(copy).unwrap_or(&placed.centres_whole))
                .copied()
                .collect();
            let measure = |centres: &[[f64; 2]]| {
                let h = hausdorff(centres, &centreline) / pitch;
                (h, disc_coverage(centres, radius, whole, false).iou)
            };
            let (h, iou) = measure(&centres);
            if cfg.within_tolerance(h, iou) {
                return Some((h, iou));
            }
            let anew = union_placed_anew(
                &centres,
                (radius, pitch),
                (whole, &centreline),
                cfg,
                REPLACEMENT_ROUNDS,
            );
            Some(anew.map_or((h, iou), |moved| measure(&moved)))
        })
        .collect();
    Ok(CopyScores::of(
        &scores,
        (cfg.hausdorff_tolerance_pitch, cfg.iou_tolerance),
    ))
}

/// Chain `k`'s `samples` copies as the fold table predicts them, each laid where the assembly
/// lays the chain (whole target's world frame); none for a chain laid without folding.
fn chain_copies(
    (chain, placed_in_whole): (&Chain, &Placed),
    k: usize,
    scale: f64,
    model: &FoldModel,
    samples: usize,
) -> Result<Vec<Vec<[f64; 2]>>, DesignError> {
    let (sequence, layout, placed, own_scale) = match &chain.fold {
        ChainFold::Designed(run) => (
            &run.verified.sequence,
            &run.layout,
            &run.verified.score,
            run.scale,
        ),
        ChainFold::Predicted(p) => (&p.sequence, &p.layout, &p.score, p.scale),
        ChainFold::Laid(_) => return Ok(Vec::new()),
    };
    let (target, cfg) = (&chain.target, &chain.cfg);
    let search = Search {
        model,
        layouts: vec![layout.clone()],
        centreline: target.centreline_polylines(),
        target,
        cfg,
        rest_pitch_m: cfg.sim.rest_pitch(),
    };
    let candidate = candidate_of(sequence)?;
    let judged = Judged {
        candidate: &candidate,
        placed,
        scale: own_scale,
    };
    let drawn = draws(
        &cfg.spread,
        sequence.cells.len(),
        samples,
        (
            cfg.seed,
            assembly_chain_stream((ESTIMATE_STREAM, ASSEMBLY_ESTIMATE_STREAM), k),
        ),
    );
    // The copies lie at the chain's own scale; the assembly lays its chains at one scale.
    let rescale = scale / own_scale;
    predicted_copies(&search, judged, &drawn)?
        .into_iter()
        .map(|copy| {
            let at_scale: Vec<[f64; 2]> = copy
                .iter()
                .map(|p| [p[0] * rescale, p[1] * rescale])
                .collect();
            let motion = kabsch(&at_scale, &placed_in_whole.centres_whole)?;
            Ok(at_scale.iter().map(|&p| motion.apply(p)).collect())
        })
        .collect()
}

/// The search candidate of a chain's sequence: its fold directions and the ln of its cells'
/// pressure constants, on its own (only) layout.
fn candidate_of(sequence: &Sequence) -> Result<Candidate, SimError> {
    let directions = sequence.model()?.fold_directions();
    let log_c = sequence
        .resolve()?
        .iter()
        .map(|c| c.pressure_constant.ln())
        .collect();
    Ok(Candidate {
        layout: 0,
        directions,
        log_c,
    })
}
