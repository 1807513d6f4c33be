//! Fabricated copies of an assembly (`--robustness K` with several chains): every chain of a copy
//! drawn from the fabrication spread on its own, folded in full from the straight chain as its
//! verification folds it, laid where the assembly lays it (the rigid motion of its centres that
//! best fits the design's, as the folded chains are arranged into the figure on the bench), and
//! the union of the copy's chains scored against the whole target as the design's verification
//! scores it; a union outside a tolerance is placed anew as one rigid body by the placement
//! search, as a one-chain copy is placed anew.
//!
//! Every chain's draws come from its own ChaCha8 stream of the design seed
//! ([`assembly_chain_stream`]: the first chain's is a one-chain design's) before anything is
//! folded; the folds of all copies and chains then run in parallel and are collected in order, so
//! the result does not depend on the number of threads.
use std::time::Instant;

use rayon::prelude::*;
use serde::Serialize;

use crate::shape::Target;
use crate::sim::run::simulate;
use crate::sim::{Backend, Sequence};

use super::super::placement::PLACEMENT_ROUNDS;
use super::super::robustness::{CopyScores, RobustnessConfig};
use super::super::spread::{
    assembly_chain_stream, draws, fabricated, SpreadDraw, ASSEMBLY_COPIES_STREAM, COPIES_STREAM,
};
use super::super::{DesignConfig, DesignError, Reporter, Stage};
use super::refold::{lay_fold, LaidChain};
use super::score::{score_cells, union_placed_anew, AssemblyScore, ChainCells};
use super::Assembly;

/// The robustness of an assembly, by simulation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AssemblyRobustness {
    #[serde(flatten)]
    pub scores: CopyScores,
    pub seed: u64,
    /// Whether the fold table's estimate of the assembly's success lies inside `interval_95`.
    pub estimate_inside_interval: bool,
    /// For every chain, how many copies outside the tolerances miss most next to one of its
    /// cells.
    pub misses_at_chain: Vec<usize>,
    pub per_copy: Vec<AssemblyCopy>,
}

/// One fabricated copy of an assembly and how its union scored.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AssemblyCopy {
    /// What every chain drew, in the assembly's order.
    pub draws: Vec<SpreadDraw>,
    /// The union's score; `None` when a chain's simulation failed.
    pub hausdorff_pitch: Option<f64>,
    pub iou: Option<f64>,
    pub within_tolerance: bool,
    /// The chain nearest to where a copy outside the tolerances misses most: the target's point
    /// farthest outside every cell when it covers too little, else where its Hausdorff distance
    /// is attained.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub missing_at_chain: Option<usize>,
    /// Every chain's cell centres where the copy was laid, in the whole target's source frame
    /// (dotted teal in the overlay); empty when a chain's simulation failed.
    pub centers_target: Vec<Vec<[f64; 2]>>,
    /// Why a chain's simulation failed, when one did (the copy then counts as outside).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

/// Folds `cfg.copies` fabricated copies of every chain of `assembly` (designed with `design`
/// against `whole`) on `backend`, lays each where the assembly lays it and scores every copy's
/// union; returns them with the seconds they took, or `None` when no copies are asked for.
/// `progress` is told of every chain's fold, step by step, as [`Stage::Robustness`]; once it is
/// cancelled, [`DesignError::Cancelled`].
pub fn assembly_robustness(
    assembly: &Assembly,
    designed: (&Target, &DesignConfig),
    backend: Backend,
    cfg: &RobustnessConfig,
    progress: &Reporter,
) -> Result<Option<(AssemblyRobustness, f64)>, DesignError> {
    if cfg.copies == 0 {
        return Ok(None);
    }
    let started = Instant::now();
    let copies = simulated_copies(assembly, designed, backend, cfg, progress)?;
    Ok(Some((copies, started.elapsed().as_secs_f64())))
}

fn simulated_copies(
    assembly: &Assembly,
    (whole, design): (&Target, &DesignConfig),
    backend: Backend,
    cfg: &RobustnessConfig,
    progress: &Reporter,
) -> Result<AssemblyRobustness, DesignError> {
    cfg.validate()?;
    let chains = &assembly.chains;
    let drawn: Vec<Vec<SpreadDraw>> = chains
        .iter()
        .enumerate()
        .map(|(k, c)| {
            let cells = c.chain.fold.sequence().cells.len();
            let stream = assembly_chain_stream((COPIES_STREAM, ASSEMBLY_COPIES_STREAM), k);
            draws(&cfg.spread, cells, cfg.copies, (cfg.seed, stream))
        })
        .collect();
    let fabricated_copies: Vec<(usize, Sequence)> = (0..cfg.copies)
        .flat_map(|copy| chains.iter().enumerate().map(move |(k, c)| (copy, k, c)))
        .map(|(copy, k, c)| Ok((k, fabricated(c.chain.fold.sequence(), &drawn[k][copy])?.0)))
        .collect::<Result<_, DesignError>>()?;
    progress.begin(Stage::Robustness, fabricated_copies.len(), 1, &design.sim);
    let laid: Vec<Result<LaidChain, String>> = fabricated_copies
        .into_par_iter()
        .map(|(k, sequence)| {
            let mut watch = progress.watch();
            let folded = simulate(sequence, backend, None, &mut |_| watch.step());
            watch.finish();
            let on_chain = |e: String| format!("chain {}: {e}", k + 1);
            let folded = folded.map_err(|e| on_chain(e.to_string()))?;
            lay_fold(&folded, assembly.scale, &chains[k].placed.centres_whole).map_err(on_chain)
        })
        .collect();
    progress.check()?;
    let per_copy: Vec<AssemblyCopy> = laid
        .chunks(chains.len().max(1))
        .enumerate()
        .map(|(copy, laid)| {
            let draws = drawn.iter().map(|d| d[copy].clone()).collect();
            scored_copy(draws, laid, assembly, (whole, design))
        })
        .collect();
    let scores: Vec<Option<(f64, f64)>> = per_copy
        .iter()
        .map(|c| Some((c.hausdorff_pitch?, c.iou?)))
        .collect();
    let mut misses_at_chain = vec![0; chains.len()];
    for k in per_copy.iter().filter_map(|c| c.missing_at_chain) {
        misses_at_chain[k] += 1;
    }
    let scores = CopyScores::of(&scores, cfg.tolerances);
    let [lo, hi] = scores.interval_95;
    Ok(AssemblyRobustness {
        estimate_inside_interval: (lo..=hi).contains(&assembly.estimate.within_fraction),
        scores,
        seed: cfg.seed,
        misses_at_chain,
        per_copy,
    })
}

/// One copy from its chains' draws and laid folds: the union scored, or the first chain's error.
fn scored_copy(
    draws: Vec<SpreadDraw>,
    laid: &[Result<LaidChain, String>],
    assembly: &Assembly,
    (whole, design): (&Target, &DesignConfig),
) -> AssemblyCopy {
    let mut copy = AssemblyCopy {
        draws,
        hausdorff_pitch: None,
        iou: None,
        within_tolerance: false,
        missing_at_chain: None,
        centers_target: Vec::new(),
        error: None,
    };
    let laid: Vec<&LaidChain> = match laid.iter().map(Result::as_ref).collect() {
        Ok(laid) => laid,
        Err(e) => {
            copy.error = Some(e.clone());
            return copy;
        }
    };
    let mut cells: Vec<Vec<[f64; 2]>> = laid.iter().map(|c| c.centres_whole.clone()).collect();
    let radius = laid.first().map_or(0.0, |c| c.radius);
    let cells_of = (radius, assembly.score.pitch_target);
    let score = union_score(&mut cells, cells_of, (whole, design));
    copy.hausdorff_pitch = Some(score.hausdorff_pitch);
    copy.iou = Some(score.iou);
    copy.within_tolerance = score.within_tolerances;
    copy.centers_target = cells
        .iter()
        .map(|c| c.iter().map(|&p| whole.to_source(p)).collect())
        .collect();
    if !score.within_tolerances {
        copy.missing_at_chain =
            nearest_chain(&cells, whole.from_source(miss_point(&score, design)));
    }
    copy
}

/// The union of a copy's `cells` (by chain, whole target's world frame; of `radius`, errors in
/// `pitch`, target units) scored against `whole`, and where it misses a tolerance as laid, placed
/// anew as one rigid body (the full placement search from where it lies) with `cells` moved to
/// where it was scored.
fn union_score(
    cells: &mut [Vec<[f64; 2]>],
    (radius, pitch): (f64, f64),
    (whole, design): (&Target, &DesignConfig),
) -> AssemblyScore {
    let scored = |cells: &[Vec<[f64; 2]>]| {
        let chains: Vec<ChainCells> = cells
            .iter()
            .map(|c| ChainCells {
                centres_whole: c,
                radius,
            })
            .collect();
        score_cells(&chains, pitch, whole, design)
    };
    let laid = scored(cells);
    if laid.within_tolerances {
        return laid;
    }
    let centreline = whole.centreline_polylines();
    let context = (whole, centreline.as_slice());
    let Some(moved) = union_placed_anew(
        &cells.concat(),
        (radius, pitch),
        context,
        design,
        PLACEMENT_ROUNDS,
    ) else {
        return laid;
    };
    let mut moved = moved.into_iter();
    for chain in cells.iter_mut() {
        chain.iter_mut().zip(&mut moved).for_each(|(p, q)| *p = q);
    }
    scored(cells)
}

/// Where a union outside the tolerances misses most, in the target's source frame.
fn miss_point(score: &AssemblyScore, design: &DesignConfig) -> [f64; 2] {
    match score.deepest_uncovered {
        Some(u) if score.iou < design.iou_tolerance => u.at_source,
        _ => score.hausdorff_farthest_target,
    }
}

/// The chain with the cell nearest to `at`, of chains' cells by chain (whole target's world
/// frame).
fn nearest_chain(cells: &[Vec<[f64; 2]>], at: [f64; 2]) -> Option<usize> {
    let d2 = |p: &[f64; 2]| (p[0] - at[0]).powi(2) + (p[1] - at[1]).powi(2);
    let nearest_of = |c: &[[f64; 2]]| c.iter().map(d2).fold(f64::INFINITY, f64::min);
    (0..cells.len()).min_by(|&a, &b| nearest_of(&cells[a]).total_cmp(&nearest_of(&cells[b])))
}
