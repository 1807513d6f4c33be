//! Separate shapes near one pitch. Their chains are the same cells, so the assembly draws them
//! at one scale and counts its errors in their mean pitch; a shape designed at a pitch far from
//! the others' is drawn too large or too small for it, and a shape on its bound at a pitch
//! longer than the mean is pushed over it. So where the union of the shapes, each designed at
//! the pitch its own design prefers, misses, they are designed again near one pitch, as the
//! pieces of a cut shape are ([`crate::shape::Target::with_design_pitch`]), and the better
//! assembly is kept. A design that simulates its chains asks the fold table first: the shapes
//! are designed again only where the table predicts fewer misses of a tolerance near the pitch
//! (the whole's or a shape's alone) than at their own pitches, since a redesign simulates every
//! chain of the shapes again and a smaller predicted misfit alone is within the table's error.
use serde::Serialize;

use crate::shape::{ShapePart, Shapes};

use super::super::layout::off_design_pitch;
use super::super::{DesignConfig, DesignError};
use super::ladder::{climb, Attempt, Chosen, Context};
use super::score::{at_best_common_scale, score_union, AssemblyScore, Placed};
use super::Chain;

/// Every shape's chains placed at their best common scale.
pub(super) struct Union {
    /// Every chain, shape by shape, with its shape's offset into the whole's frame.
    pub chains: Vec<(Chain, [f64; 2])>,
    /// Every shape's counts tried.
    pub attempts: Vec<Vec<Attempt>>,
    pub scale: f64,
    pub placed: Vec<Placed>,
    pub score: AssemblyScore,
    /// Every shape's chains against the shape alone, where the union lays them.
    pub shape_scores: Vec<AssemblyScore>,
}

/// The shapes designed again near one pitch, where their own pitches' union missed.
#[derive(Clone, Debug, Serialize)]
pub struct OnePitch {
    /// The pitch, target units: the layout pitch of the chain that fits worst where the union
    /// at the shapes' own pitches lays it ([`reference`]).
    pub pitch_target: f64,
    /// That chain, by its index in the union at the shapes' own pitches (from 0).
    pub from_chain: usize,
    /// The shapes designed again (the others' chains all lay within
    /// [`DESIGN_PITCH_FREEDOM`](super::super::layout::DESIGN_PITCH_FREEDOM)
    /// of the pitch already), by name.
    pub redesigned: Vec<String>,
    /// The union with every shape at its own pitch.
    pub own_pitches: AssemblyScore,
    /// The fold table's prediction of both unions, which decides whether the shapes are designed
    /// again; absent when nothing is simulated (the unions above are predictions already).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub predicted: Option<PredictedUnions>,
    /// The union with those shapes designed again near the pitch; absent where the prediction
    /// near the pitch missed no fewer tolerances, so that they were not.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub near_pitch: Option<AssemblyScore>,
    /// Whether the union near the pitch ranks before the other ([`ranks_before`]), and is the
    /// assembly.
    pub kept: bool,
}

/// The fold table's prediction of the two unions a simulated design chooses between.
#[derive(Clone, Debug, Serialize)]
pub struct PredictedUnions {
    pub own_pitches: AssemblyScore,
    pub near_pitch: AssemblyScore,
    /// Whether the union near the pitch misses fewer tolerances (the whole's and every shape's
    /// alone), so that the shapes are designed again.
    pub fewer_misses_near: bool,
}

/// Every shape's ladder climbed, at the pitch its own design prefers, and the chains placed;
/// where that union misses both tolerances and the target has several shapes, the shapes whose
/// chains lie beyond [`DESIGN_PITCH_FREEDOM`](super::super::layout::DESIGN_PITCH_FREEDOM)
/// of one pitch ([`reference`]) designed again near it, and the better union kept.
pub(super) fn designed(
    context: &Context,
    shapes: &Shapes,
    max_chains: usize,
) -> Result<(Union, Option<OnePitch>), DesignError> {
    let cfg = context.cfg;
    let own = union_of(climb(context, shapes, max_chains, Vec::new())?, shapes, cfg)?;
    if own.score.within_tolerances || shapes.parts.len() < 2 {
        return Ok((own, None));
    }
    let from_chain = reference(&own, cfg);
    let pitch = own.chains[from_chain].0.fold.layout().pitch;
    let kept = kept_near(&own, shapes.parts.len(), pitch);
    if kept.iter().all(Option::is_some) {
        return Ok((own, None));
    }
    let near = near_pitch_shapes(shapes, pitch);
    let redesigned = shapes
        .parts
        .iter()
        .zip(&kept)
        .filter(|(_, k)| k.is_none())
        .map(|(part, _)| part.target.name().to_string())
        .collect();
    let mut report = OnePitch {
        pitch_target: pitch,
        from_chain,
        redesigned,
        own_pitches: own.score.clone(),
        predicted: None,
        near_pitch: None,
        kept: false,
    };
    if context.simulate.is_some() {
        let predicted = predicted_unions(context, shapes, &near, max_chains, &kept)?;
        let worth_it = predicted.fewer_misses_near;
        report.predicted = Some(predicted);
        if !worth_it {
            return Ok((own, Some(report)));
        }
    }
    let again = union_of(climb(context, &near, max_chains, kept)?, shapes, cfg)?;
    report.kept = ranks_before(&again, &own, cfg);
    report.near_pitch = Some(again.score.clone());
    Ok((if report.kept { again } else { own }, Some(report)))
}

/// `shapes` with every shape's design held near `pitch`.
fn near_pitch_shapes(shapes: &Shapes, pitch: f64) -> Shapes {
    Shapes {
        whole: shapes.whole.clone(),
        parts: shapes
            .parts
            .iter()
            .map(|part| ShapePart {
                target: part.target.clone().with_design_pitch(pitch),
                ..part.clone()
            })
            .collect(),
    }
}

/// The fold table's unions of `shapes` at their own pitches and of `near` (the shapes that
/// `kept` keeps at their own pitches' prediction, the others climbed again), and whether the
/// latter misses fewer tolerances: a few seconds of predictions against the minutes a redesign
/// simulates.
fn predicted_unions(
    context: &Context,
    shapes: &Shapes,
    near: &Shapes,
    max_chains: usize,
    kept: &[Option<Chosen>],
) -> Result<PredictedUnions, DesignError> {
    let cfg = context.cfg;
    let predicting = Context {
        simulate: None,
        ..*context
    };
    let own = union_of(
        climb(&predicting, shapes, max_chains, Vec::new())?,
        shapes,
        cfg,
    )?;
    let keep = (0..shapes.parts.len())
        .map(|k| kept[k].as_ref().map(|_| chosen_of(&own, k)))
        .collect();
    let again = union_of(climb(&predicting, near, max_chains, keep)?, shapes, cfg)?;
    Ok(PredictedUnions {
        fewer_misses_near: misses(&again) < misses(&own),
        own_pitches: own.score,
        near_pitch: again.score,
    })
}

/// Whether union `a` ranks before `b`: fewer misses of both tolerances, counting the whole
/// target's and every shape's alone (a union within that puts a shape outside is not better
/// than one just outside with every shape within), then the whole's smaller misfit.
fn ranks_before(a: &Union, b: &Union, cfg: &DesignConfig) -> bool {
    let misfit = |u: &Union| cfg.misfit(0.0, u.score.hausdorff_pitch, u.score.iou);
    misses(a)
        .cmp(&misses(b))
        .then(misfit(a).total_cmp(&misfit(b)))
        .is_lt()
}

/// How many of `union`'s scores miss a tolerance: the whole target's and every shape's alone.
fn misses(union: &Union) -> usize {
    std::iter::once(&union.score)
        .chain(&union.shape_scores)
        .filter(|s| !s.within_tolerances)
        .count()
}

/// The chain whose pitch the shapes are designed again near: the one whose fit where the union
/// lays it misses most, or lies nearest its bound (the largest misfit); the first such.
fn reference(union: &Union, cfg: &DesignConfig) -> usize {
    let misfit = |p: &Placed| cfg.misfit(0.0, p.score.hausdorff_pitch, p.score.iou);
    (0..union.placed.len())
        .reduce(|a, b| {
            if misfit(&union.placed[b]) > misfit(&union.placed[a]) {
                b
            } else {
                a
            }
        })
        .expect("an assembly has chains")
}

/// Every shape's chosen chains and counts, kept where all its chains' layout pitches lie within
/// [`DESIGN_PITCH_FREEDOM`](super::super::layout::DESIGN_PITCH_FREEDOM) of `pitch`;
/// none where the shape is to be designed again.
fn kept_near(union: &Union, shapes: usize, pitch: f64) -> Vec<Option<Chosen>> {
    let within = |c: &Chain| {
        let (off, most) = off_design_pitch(c.fold.layout().pitch, pitch);
        off <= most
    };
    (0..shapes)
        .map(|k| {
            let chosen = chosen_of(union, k);
            chosen.0.iter().all(within).then_some(chosen)
        })
        .collect()
}

/// Shape `k`'s chains in `union` and the counts it tried.
fn chosen_of(union: &Union, k: usize) -> Chosen {
    let chains = union
        .chains
        .iter()
        .filter(|(c, _)| c.shape == k)
        .map(|(c, _)| c.clone())
        .collect();
    (chains, union.attempts[k].clone())
}

/// The shapes' chosen chains placed at their best common scale against the whole.
fn union_of(
    chosen: Vec<Chosen>,
    shapes: &Shapes,
    cfg: &DesignConfig,
) -> Result<Union, DesignError> {
    let mut chains: Vec<(Chain, [f64; 2])> = Vec::new();
    let mut attempts = Vec::new();
    for (shape, (shape_chains, tried)) in chosen.into_iter().enumerate() {
        let offset = shapes.parts[shape].offset;
        chains.extend(shape_chains.into_iter().map(|c| (c, offset)));
        attempts.push(tried);
    }
    let refs: Vec<(&Chain, [f64; 2])> = chains.iter().map(|(c, o)| (c, *o)).collect();
    let (scale, placed, score) = at_best_common_scale(&refs, &shapes.whole, cfg)?;
    let shape_scores = shape_scores(shapes, &chains, &placed, cfg);
    Ok(Union {
        chains,
        attempts,
        scale,
        placed,
        score,
        shape_scores,
    })
}

/// Every shape's chains against the shape alone, where the assembly placed them.
fn shape_scores(
    shapes: &Shapes,
    chains: &[(Chain, [f64; 2])],
    placed: &[Placed],
    cfg: &DesignConfig,
) -> Vec<AssemblyScore> {
    (0..shapes.parts.len())
        .map(|k| {
            let part = &shapes.parts[k];
            let own: Vec<Placed> = chains
                .iter()
                .zip(placed)
                .filter(|((c, _), _)| c.shape == k)
                .map(|(_, p)| Placed {
                    centres_whole: p
                        .centres_whole
                        .iter()
                        .map(|q| [q[0] - part.offset[0], q[1] - part.offset[1]])
                        .collect(),
                    ..p.clone()
                })
                .collect();
            let own_refs: Vec<&Placed> = own.iter().collect();
            score_union(&own_refs, &part.target, cfg)
        })
        .collect()
}
