//! Scoring an assembly of chains: every chain placed at one scale (all are the same cells), and
//! the union of their cells measured against the whole target as one chain's are.
use serde::Serialize;

use crate::shape::{disc_coverage, hausdorff_farthest, Target};

use super::super::ceiling::Uncovered;
use super::super::layout::Layout;
use super::super::placement::{refine_pose, rmsd_pitch, Placement};
use super::super::verify::{shape_score, ShapeScore};
use super::super::{DesignConfig, DesignError};
use super::Chain;

/// How an assembly of chains covers its target, scored as one chain is: the Hausdorff distance
/// of all their cell centres to the whole centreline and the IoU of all their cells with the whole
/// region, gaps and overlaps between the chains included.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AssemblyScore {
    pub cells: usize,
    /// The pitch the errors are counted in: the chains' layout pitches at the assembly's scale,
    /// weighted by their cells, target units.
    pub pitch_target: f64,
    pub hausdorff_pitch: f64,
    /// Where the Hausdorff distance is attained, in the target's source frame.
    pub hausdorff_farthest_target: [f64; 2],
    /// IoU of all the chains' cells (discs of their outer radius) with the whole target region.
    pub iou: f64,
    /// Where the target lies farthest outside every cell; absent when the cells cover it all.
    pub deepest_uncovered: Option<Uncovered>,
    /// The deepest overlap between cells of two different chains, absent when no two touch.
    pub overlap: Option<ChainOverlap>,
    /// Whether both tolerances are met.
    pub within_tolerances: bool,
}

/// Two chains' cells overlapping: folded apart they fit, laid side by side they would push.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ChainOverlap {
    /// The two chains, by their index in the assembly (from 0).
    pub chains: [usize; 2],
    /// How far their nearest cells' discs overlap, pitches.
    pub depth_pitch: f64,
}

/// A chain placed in the assembly.
#[derive(Clone, Debug)]
pub struct Placed {
    /// Its score against its own target, placed at the assembly's scale.
    pub score: ShapeScore,
    /// Its cell centres in the whole target's world frame.
    pub centres_whole: Vec<[f64; 2]>,
    /// Its cells' outer radius, target units.
    pub radius: f64,
    /// Its layout's pitch scaled as its cells were, target units: the unit its errors are in.
    pub pitch: f64,
}

/// `chain` placed on its own target at `scale` target units per simulation metre (its turn and
/// shift searched as a fold's are, its scale fixed), and moved by `offset` into the whole's frame.
/// Its errors are counted in its layout's pitch scaled with its cells: a chain drawn larger than
/// its own design drew it has a longer pitch, as its cells are larger.
pub fn place_at(chain: &Chain, scale: f64, offset: [f64; 2]) -> Result<Placed, DesignError> {
    let (world, own_scale) = chain.folded_world();
    let centre = crate::shape::centroid(&world);
    let factor = scale / own_scale;
    let world: Vec<[f64; 2]> = world
        .iter()
        .map(|p| {
            [
                centre[0] + factor * (p[0] - centre[0]),
                centre[1] + factor * (p[1] - centre[1]),
            ]
        })
        .collect();
    let radius = chain.cfg.sim.cell_outer_radius() * scale;
    let placement = Placement {
        scale_range: (1.0, 1.0),
        ..chain.cfg.placement()
    };
    let own = chain.fold.layout();
    let layout = Layout {
        pitch: own.pitch * factor,
        ..own.clone()
    };
    let score = shape_score(&world, radius, placement, &layout, &chain.target)?;
    let centres_whole = score
        .centers_target
        .iter()
        .map(|&p| {
            let q = chain.target.from_source(p);
            [q[0] + offset[0], q[1] + offset[1]]
        })
        .collect();
    Ok(Placed {
        score,
        centres_whole,
        radius,
        pitch: layout.pitch,
    })
}

/// The union of `placed` chains (all of one cell radius) against `whole`, errors in their
/// pitches weighted by their cells.
pub fn score_union(placed: &[&Placed], whole: &Target, cfg: &DesignConfig) -> AssemblyScore {
    let cells: Vec<ChainCells> = placed
        .iter()
        .map(|p| ChainCells {
            centres_whole: &p.centres_whole,
            radius: p.radius,
        })
        .collect();
    score_cells(&cells, mean_pitch(placed), whole, cfg)
}

/// One chain's cells where an assembly lays them.
#[derive(Clone, Copy, Debug)]
pub struct ChainCells<'a> {
    /// Its cell centres in the whole target's world frame.
    pub centres_whole: &'a [[f64; 2]],
    /// Its cells' outer radius, target units.
    pub radius: f64,
}

/// The union of `chains` (all of the first one's cell radius) against `whole`, errors in
/// `pitch` (target units).
pub fn score_cells(
    chains: &[ChainCells],
    pitch: f64,
    whole: &Target,
    cfg: &DesignConfig,
) -> AssemblyScore {
    let centres: Vec<[f64; 2]> = chains
        .iter()
        .flat_map(|c| c.centres_whole.iter().copied())
        .collect();
    let radius = chains.first().map_or(0.0, |c| c.radius);
    let (hausdorff, farthest) = hausdorff_farthest(&centres, &whole.centreline_polylines());
    let coverage = disc_coverage(&centres, radius, whole, true);
    let hausdorff_pitch = hausdorff / pitch;
    AssemblyScore {
        cells: centres.len(),
        pitch_target: pitch,
        hausdorff_pitch,
        hausdorff_farthest_target: whole.to_source(farthest),
        iou: coverage.iou,
        deepest_uncovered: Uncovered::of(&coverage, pitch, whole),
        overlap: deepest_overlap(chains, pitch),
        within_tolerances: cfg.within_tolerance(hausdorff_pitch, coverage.iou),
    }
}

/// A fabricated copy's cells (`centres`, every chain's, whole target's world frame) placed anew
/// as one rigid body by the last `rounds` rounds of the placement search, turned and shifted at
/// the assembly's scale: the freedom a one-chain copy outside a tolerance has, its whole fold
/// placed anew, given here to the union (each chain keeps its place in it). `None` where the
/// configuration places nothing by a goal.
pub(super) fn union_placed_anew(
    centres: &[[f64; 2]],
    (radius, pitch): (f64, f64),
    (whole, centreline): (&Target, &[Vec<[f64; 2]>]),
    cfg: &DesignConfig,
    rounds: usize,
) -> Option<Vec<[f64; 2]>> {
    let goal = cfg.placement().goal?;
    Some(refine_pose(
        centres,
        radius,
        &goal,
        (pitch, centreline, whole),
        rounds,
    ))
}

/// The deepest overlap between cells of two different chains, pitches.
fn deepest_overlap(chains: &[ChainCells], pitch: f64) -> Option<ChainOverlap> {
    let mut deepest: Option<ChainOverlap> = None;
    for (a, pa) in chains.iter().enumerate() {
        for (b, pb) in chains.iter().enumerate().skip(a + 1) {
            for p in pa.centres_whole {
                for q in pb.centres_whole {
                    let depth = (pa.radius + pb.radius - (p[0] - q[0]).hypot(p[1] - q[1])) / pitch;
                    if depth > 0.0 && deepest.is_none_or(|d| depth > d.depth_pitch) {
                        deepest = Some(ChainOverlap {
                            chains: [a, b],
                            depth_pitch: depth,
                        });
                    }
                }
            }
        }
    }
    deepest
}

/// The placed chains' pitches weighted by their cells, target units.
fn mean_pitch(placed: &[&Placed]) -> f64 {
    let (sum, cells) = placed.iter().fold((0.0, 0usize), |(s, n), p| {
        let cells = p.centres_whole.len();
        (s + p.pitch * cells as f64, n + cells)
    });
    sum / cells.max(1) as f64
}

/// Whether score `a` ranks before `b`: within both tolerances first, then the smaller misfit.
pub fn better(a: &AssemblyScore, b: &AssemblyScore, cfg: &DesignConfig) -> bool {
    let misfit = |s: &AssemblyScore| cfg.misfit(0.0, s.hausdorff_pitch, s.iou);
    match (a.within_tolerances, b.within_tolerances) {
        (true, false) => true,
        (false, true) => false,
        _ => misfit(a) < misfit(b),
    }
}

/// Scales tried between the chains' smallest and largest own scale, besides those and their mean.
const SCALES_BETWEEN: usize = 4;

/// The chains (each with the offset of its shape into the whole's frame) placed at the one
/// scale that scores best: of their own scales, their cell-weighted mean and
/// [`SCALES_BETWEEN`] more between the smallest and largest, the one whose union meets both
/// tolerances against `whole` (first), with the fewest chains missing them on their own target
/// (then), and the least misfit. Returns the scale, every chain placed, and the union's score.
pub fn at_best_common_scale(
    chains: &[(&Chain, [f64; 2])],
    whole: &Target,
    cfg: &DesignConfig,
) -> Result<(f64, Vec<Placed>, AssemblyScore), DesignError> {
    let refs: Vec<&Chain> = chains.iter().map(|(c, _)| *c).collect();
    let mut candidates = candidate_scales(&refs);
    candidates.sort_by(f64::total_cmp);
    candidates.dedup();
    let key = |score: &AssemblyScore, placed: &[Placed]| {
        let missing = placed
            .iter()
            .filter(|p| !cfg.within_tolerance(p.score.hausdorff_pitch, p.score.iou))
            .count();
        let misfit = cfg.misfit(0.0, score.hausdorff_pitch, score.iou);
        (!score.within_tolerances, missing, misfit)
    };
    // (misses, chains missing, misfit), scale, placed, score.
    type AtScale = ((bool, usize, f64), f64, Vec<Placed>, AssemblyScore);
    let mut best: Option<AtScale> = None;
    for scale in candidates {
        let placed = chains
            .iter()
            .map(|(c, offset)| place_at(c, scale, *offset))
            .collect::<Result<Vec<_>, _>>()?;
        let refs: Vec<&Placed> = placed.iter().collect();
        let score = score_union(&refs, whole, cfg);
        let k = key(&score, &placed);
        let ahead = best.as_ref().is_none_or(|(b, ..)| {
            (k.0, k.1)
                .cmp(&(b.0, b.1))
                .then(k.2.total_cmp(&b.2))
                .is_lt()
        });
        if ahead {
            best = Some((k, scale, placed, score));
        }
    }
    let (_, scale, mut placed, score) = best.expect("an assembly has chains");
    // Separate shapes keep their own placements: each must fit its own shape too (the letters
    // of a logo), where a cut shape's pieces are judged only as their union.
    let one_shape = chains.iter().all(|(c, _)| c.shape == chains[0].0.shape);
    let score = if placed.len() > 1 && one_shape {
        let moved = refine_poses(&mut placed, whole, cfg, score);
        for ((chain, offset), p) in chains.iter().zip(&mut placed) {
            p.score = own_score_where_placed(chain, *offset, p, cfg);
        }
        moved
    } else {
        score
    };
    Ok((scale, placed, score))
}

/// Shifts and turns of a chain tried by [`refine_poses`] at first: a tenth of a pitch, 3 deg.
const POSE_STEPS: (f64, f64) = (0.1, 3.0);

/// Rounds of [`refine_poses`]; each that moves no chain halves the steps.
const POSE_ROUNDS: usize = 12;

/// Each chain of an assembly moved as a rigid body (shifted along x and y, turned about its
/// centroid) while its union with the others gains margin on the tolerances: the chains fold
/// apart and are laid by hand, and each was placed on its own piece, not against the whole.
/// A move is kept when the union meets both tolerances where it did not, or its smaller margin
/// grows (IoU above its tolerance, and the Hausdorff distance below its own weighed at 0.2 per
/// pitch: 0.05 pitch as 0.01 IoU). Returns the union's score at the poses reached.
fn refine_poses(
    placed: &mut [Placed],
    whole: &Target,
    cfg: &DesignConfig,
    score: AssemblyScore,
) -> AssemblyScore {
    let key = |s: &AssemblyScore| {
        let iou_margin = s.iou - cfg.iou_tolerance;
        let hausdorff_margin = 0.2 * (cfg.hausdorff_tolerance_pitch - s.hausdorff_pitch);
        (!s.within_tolerances, -iou_margin.min(hausdorff_margin))
    };
    let ahead = |a: (bool, f64), b: (bool, f64)| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)).is_lt();
    let mut best = score;
    let (mut shift, mut turn) = (POSE_STEPS.0 * best.pitch_target, POSE_STEPS.1.to_radians());
    for _ in 0..POSE_ROUNDS {
        let mut moved = false;
        for i in 0..placed.len() {
            for (dx, dy, da) in [
                (shift, 0.0, 0.0),
                (-shift, 0.0, 0.0),
                (0.0, shift, 0.0),
                (0.0, -shift, 0.0),
                (0.0, 0.0, turn),
                (0.0, 0.0, -turn),
            ] {
                let before = std::mem::take(&mut placed[i].centres_whole);
                placed[i].centres_whole = moved_rigidly(&before, [dx, dy], da);
                let refs: Vec<&Placed> = placed.iter().collect();
                let trial = score_union(&refs, whole, cfg);
                if ahead(key(&trial), key(&best)) {
                    best = trial;
                    moved = true;
                } else {
                    placed[i].centres_whole = before;
                }
            }
        }
        if !moved {
            shift *= 0.5;
            turn *= 0.5;
        }
    }
    best
}

/// `points` turned by `angle` (rad) about their centroid and shifted by `shift`.
fn moved_rigidly(points: &[[f64; 2]], shift: [f64; 2], angle: f64) -> Vec<[f64; 2]> {
    let c = crate::shape::centroid(points);
    let (s, co) = angle.sin_cos();
    points
        .iter()
        .map(|p| {
            let (x, y) = (p[0] - c[0], p[1] - c[1]);
            [
                c[0] + co * x - s * y + shift[0],
                c[1] + s * x + co * y + shift[1],
            ]
        })
        .collect()
}

/// A chain's score against its own target where the assembly lays it (`placed.centres_whole`,
/// moved back by its shape's `offset`): as [`place_at`] scores it, without placing it again.
fn own_score_where_placed(
    chain: &Chain,
    offset: [f64; 2],
    placed: &Placed,
    cfg: &DesignConfig,
) -> ShapeScore {
    let world: Vec<[f64; 2]> = placed
        .centres_whole
        .iter()
        .map(|q| [q[0] - offset[0], q[1] - offset[1]])
        .collect();
    let cells = [ChainCells {
        centres_whole: &world,
        radius: placed.radius,
    }];
    let union = score_cells(&cells, placed.pitch, &chain.target, cfg);
    ShapeScore {
        centers_target: world.iter().map(|&p| chain.target.to_source(p)).collect(),
        cell_radius_target: placed.radius,
        rmsd_pitch: rmsd_pitch(&world, &chain.fold.layout().points, placed.pitch),
        hausdorff_pitch: union.hausdorff_pitch,
        hausdorff_farthest_target: union.hausdorff_farthest_target,
        iou: union.iou,
        deepest_uncovered: union.deepest_uncovered,
        ..placed.score.clone()
    }
}

/// The scales an assembly of `chains` is tried at: their own, their mean weighted by their
/// cells, and [`SCALES_BETWEEN`] evenly between the smallest and the largest.
fn candidate_scales(chains: &[&Chain]) -> Vec<f64> {
    let scales: Vec<f64> = chains.iter().map(|c| c.fold.scale()).collect();
    let cells: Vec<f64> = chains
        .iter()
        .map(|c| c.fold.layout().cells() as f64)
        .collect();
    let mean =
        scales.iter().zip(&cells).map(|(s, n)| s * n).sum::<f64>() / cells.iter().sum::<f64>();
    let (lo, hi) = scales
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &s| {
            (lo.min(s), hi.max(s))
        });
    let between =
        (1..=SCALES_BETWEEN).map(|k| lo + (hi - lo) * k as f64 / (SCALES_BETWEEN + 1) as f64);
    scales
        .iter()
        .copied()
        .chain([mean])
        .chain(between.filter(move |_| hi > lo))
        .collect()
}

impl Chain {
    /// Its cell centres where its own design placed them on its target (world units, y up), and
    /// the scale they are at (target units per simulation metre).
    pub fn folded_world(&self) -> (Vec<[f64; 2]>, f64) {
        let world = self
            .fold
            .score()
            .centers_target
            .iter()
            .map(|&p| self.target.from_source(p))
            .collect();
        (world, self.fold.scale())
    }
}

#[cfg(test)]
mod tests {
    use super::super::laid::lay;
    use super::super::ChainFold;
    use super::*;
    use crate::shape::{Frame, Mask, SourceKind};

    /// Two cells laid along a bar 2 long and 1 wide (predicted, not simulated).
    fn laid_bar() -> Chain {
        let frame = Frame {
            origin: [-1.0, 2.0],
            pixel_size: 0.02,
        };
        let mask = Mask::from_fn(200, 200, |c, r| {
            let p = frame.pixel_centre(c as f64, r as f64);
            (0.0..=2.0).contains(&p[0]) && (-0.5..=0.5).contains(&p[1])
        });
        let target = Target::from_mask("bar", SourceKind::Mask, mask, frame).unwrap();
        let cfg = DesignConfig::default();
        let laid = lay(&target, 1.0, 1.5, &cfg, None).unwrap();
        Chain {
            shape: 0,
            target,
            cfg,
            fold: ChainFold::Laid(Box::new(laid)),
        }
    }

    /// Drawn at twice its own scale, a chain's cells are twice as large and as far apart, and
    /// its errors are counted in a pitch twice as long: the union of that one chain scores as
    /// the chain does.
    #[test]
    fn a_chain_drawn_larger_counts_its_errors_in_a_longer_pitch() {
        let chain = laid_bar();
        let own = chain.fold.scale();
        let at_own = place_at(&chain, own, [0.0; 2]).unwrap();
        let twice = place_at(&chain, 2.0 * own, [0.0; 2]).unwrap();
        assert!((at_own.pitch - chain.fold.layout().pitch).abs() < 1e-12);
        assert!((twice.pitch - 2.0 * at_own.pitch).abs() < 1e-9);
        assert!((twice.radius - 2.0 * at_own.radius).abs() < 1e-9);
        let union = score_union(&[&twice], &chain.target, &chain.cfg);
        assert_eq!(union.pitch_target, twice.pitch);
        assert!(
            (union.hausdorff_pitch - twice.score.hausdorff_pitch).abs() < 1e-9,
            "union {} against the chain's own {}",
            union.hausdorff_pitch,
            twice.score.hausdorff_pitch
        );
    }

    /// Two copies of one chain on a bar, one laid a third of a pitch off it: moving the chains
    /// as rigid bodies brings the stray one back, so their union covers more of the bar, and a
    /// chain that was not moved scores where it lies as its own placement scored it.
    #[test]
    fn a_stray_chain_is_moved_back_onto_the_target() {
        let chain = laid_bar();
        let cfg = &chain.cfg;
        let scale = chain.fold.scale();
        let on = place_at(&chain, scale, [0.0; 2]).unwrap();
        let mut off = on.clone();
        let third = on.pitch / 3.0;
        off.centres_whole = moved_rigidly(&on.centres_whole, [0.0, third], 0.0);
        let before = score_union(&[&on, &off], &chain.target, cfg);
        let mut placed = vec![on.clone(), off];
        let after = refine_poses(&mut placed, &chain.target, cfg, before.clone());
        assert!(
            after.iou > before.iou + 0.05,
            "{} -> {}",
            before.iou,
            after.iou
        );
        let stray = &placed[1].centres_whole;
        let back = (stray[0][1] - on.centres_whole[0][1]).abs();
        assert!(
            back < 0.5 * third,
            "still {back} off, a third of a pitch is {third}"
        );

        let rescored = own_score_where_placed(&chain, [0.0; 2], &on, cfg);
        assert!((rescored.iou - on.score.iou).abs() < 1e-9);
        assert!((rescored.hausdorff_pitch - on.score.hausdorff_pitch).abs() < 1e-9);
        assert!((rescored.rmsd_pitch - on.score.rmsd_pitch).abs() < 1e-9);
    }
}
