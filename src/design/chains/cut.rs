//! A shape cut into pieces, a chain each, as the fold table predicts them: at every magnet
//! force, with the pieces' chains each at the pitch its own design prefers or all near the
//! longest piece's, the cut whose union the fold table predicts best.
use crate::shape::{split_centreline, SplitRule, Target};
use crate::sim::FoldDirection;

use super::super::predict::predict;
use super::super::turning::BEYOND_RANGE_WARNING_DEG;
use super::super::{DesignConfig, DesignError};
use super::ladder::Context;
use super::laid::{is_short, lay};
use super::rung::{rung_union, RungUnion};
use super::score::better;
use super::{Chain, ChainFold};

/// A shape cut into chains, predicted.
pub(super) struct Cut {
    /// The one magnet force of its chains, N.
    pub magnet_force_n: f64,
    /// Pieces whose chain walks a stroke twice.
    pub doubling_back: usize,
    /// The fold table's prediction of the chains' union against the shape.
    pub union: RungUnion,
    pub chains: Vec<Chain>,
}

/// The shape cut into `chains` pieces at each magnet force, each piece predicted (or laid), and
/// the cut whose chains' union the fold table predicts best; `None` when it cannot be cut so.
///
/// The assembly draws all its chains at one scale, so chains laid at different pitches are
/// drawn too large or too small for their pieces; but on a bold stroke the longest piece's chain
/// may cover best with cells larger than the stroke width, which a short piece's design would
/// not choose alone. So at each force every piece is predicted at the pitch its own design
/// prefers, and where no force's union meets both tolerances, every force's again with every
/// piece after the longest folded one kept near that one's pitch
/// ([`Target::with_design_pitch`]).
pub(super) fn cut(
    context: &Context,
    shape: usize,
    target: &Target,
    chains: usize,
) -> Result<Option<Cut>, DesignError> {
    let Some(width) = target.stroke_width() else {
        return Ok(None);
    };
    let piece = (shape, chains);
    let mut best: Option<Cut> = None;
    let mut cuts = Vec::new();
    for force in context.cfg.forces_searched() {
        let cfg = DesignConfig {
            // Every chain of one shape at one force.
            magnet_forces_n: Some(vec![force]),
            fallback_magnet_forces_n: Some(Vec::new()),
            ..context.cfg.clone()
        };
        let (lo, hi) =
            context
                .model
                .turning_range_deg(FoldDirection::Up, FoldDirection::Up, force)?;
        let rule = SplitRule {
            width,
            sharp_rad: (lo.abs().max(hi.abs()) + BEYOND_RANGE_WARNING_DEG).to_radians(),
            max_length: (cfg.max_cells + 1) as f64 * width,
        };
        let Some((doubling_back, targets)) = pieces_of(target, chains, &rule) else {
            continue;
        };
        let Ok(own) = piece_chains(context, piece, &targets, width, &cfg, None) else {
            continue;
        };
        consider(&mut best, (force, doubling_back), own.clone(), target, &cfg)?;
        cuts.push((force, cfg, doubling_back, targets, own));
    }
    // A shape at a design pitch has its pieces at it already.
    if target.design_pitch().is_some()
        || best
            .as_ref()
            .is_some_and(|b| b.union.score.within_tolerances)
    {
        return Ok(best);
    }
    for (force, cfg, doubling_back, targets, own) in cuts {
        // With no folded piece, every piece is at its own pitch already: nothing to redo.
        let Some(longest) = longest_folded(&own) else {
            continue;
        };
        let near = Some((own.as_slice(), longest));
        if let Ok(near) = piece_chains(context, piece, &targets, width, &cfg, near) {
            consider(&mut best, (force, doubling_back), near, target, &cfg)?;
        }
    }
    Ok(best)
}

/// Keeps `predicted` (the chains of a cut at `force`, `doubling_back` of them walking a stroke
/// twice) as `best` if their union against `target` ranks before it.
fn consider(
    best: &mut Option<Cut>,
    (force, doubling_back): (f64, usize),
    predicted: Vec<Chain>,
    target: &Target,
    cfg: &DesignConfig,
) -> Result<(), DesignError> {
    let union = rung_union(cfg, &predicted, target)?;
    if best
        .as_ref()
        .is_none_or(|b| better(&union.score, &b.union.score, cfg))
    {
        *best = Some(Cut {
            magnet_force_n: force,
            doubling_back,
            union,
            chains: predicted,
        });
    }
    Ok(())
}

/// The shape's centreline cut into `chains` pieces by `rule`, as targets (at the shape's design
/// pitch, if it has one), with how many of them double back; `None` when it cannot be cut so.
fn pieces_of(target: &Target, chains: usize, rule: &SplitRule) -> Option<(usize, Vec<Target>)> {
    let pieces = split_centreline(target.centreline_graph(), chains, rule)?;
    let doubling_back = pieces.iter().filter(|p| p.doubles_back).count();
    let targets = target.split_along(pieces.into_iter().map(|p| p.graph).collect())?;
    let targets = match target.design_pitch() {
        Some(pitch) => targets
            .into_iter()
            .map(|t| t.with_design_pitch(pitch))
            .collect(),
        None => targets,
    };
    Some((doubling_back, targets))
}

/// The first folded (not laid) chain of `chains` (the longest piece's, as pieces come longest
/// first) and its layout's pitch; `None` when every chain is laid.
fn longest_folded(chains: &[Chain]) -> Option<(usize, f64)> {
    let first = chains
        .iter()
        .position(|c| !matches!(c.fold, ChainFold::Laid(_)))?;
    Some((first, chains[first].fold.layout().pitch))
}

/// The chains of a shape's pieces (longest first): with no `near`, each at the pitch its design
/// prefers; with `near = (own, (first, pitch))`, the chains of `own` up to its `first` folded
/// one kept, and the others kept near that one's `pitch` ([`longest_folded`]).
fn piece_chains(
    context: &Context,
    (shape, chains): (usize, usize),
    targets: &[Target],
    width: f64,
    cfg: &DesignConfig,
    near: Option<(&[Chain], (usize, f64))>,
) -> Result<Vec<Chain>, DesignError> {
    targets
        .iter()
        .enumerate()
        .map(|(k, t)| match near {
            Some((own, (first, _))) if k <= first => Ok(own[k].clone()),
            Some((_, (_, pitch))) => piece_chain(
                context,
                (shape, (k, chains)),
                t.clone().with_design_pitch(pitch),
                width,
                cfg,
            ),
            None => piece_chain(context, (shape, (k, chains)), t.clone(), width, cfg),
        })
        .collect()
}

/// A piece's chain, predicted by the fold table, or laid when too short for three cells (of its
/// design pitch, if it has one, else of the stroke `width`). `(shape, (k, chains))`: the piece
/// is the `k`-th (from 0) of `chains` cut from `shape`.
fn piece_chain(
    context: &Context,
    (shape, piece): (usize, (usize, usize)),
    target: Target,
    width: f64,
    cfg: &DesignConfig,
) -> Result<Chain, DesignError> {
    let force = cfg.forces_searched()[0];
    let pitch = target.design_pitch().unwrap_or(width);
    let fold = if is_short(target.centreline_graph().total_length(), pitch) {
        ChainFold::Laid(Box::new(lay(&target, pitch, force, cfg, None)?))
    } else {
        context.at_chain(shape, &target, piece, false);
        ChainFold::Predicted(Box::new(predict(
            &target,
            cfg,
            context.model,
            context.progress,
        )?))
    };
    Ok(Chain {
        shape,
        target,
        cfg: cfg.clone(),
        fold,
    })
}
