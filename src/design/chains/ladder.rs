//! A shape's ladder of chain counts: one chain as [`design`] designs it, then the shape cut into
//! two, three, ... pieces while the assembly's budget of chains lasts. Each count is predicted by
//! the fold table first and designed unless the prediction clearly misses; the first designed
//! count within both tolerances ends the ladder.
use serde::Serialize;

use crate::characterize::FoldModel;
use crate::shape::{Shapes, Target};
use crate::sim::Backend;

use super::super::predict::{near_tolerance, predict};
use super::super::{design, ChainStep, DesignConfig, DesignError, Reporter};
use super::cut::{cut, Cut};
use super::laid::{is_short, lay};
use super::score::{at_best_common_scale, better, AssemblyScore};
use super::{Chain, ChainFold};

/// What a ladder needs: the design's parameters and fold table, how chains are verified (none:
/// predicted only), and what every design and prediction reports its progress to.
pub(super) struct Context<'a> {
    pub cfg: &'a DesignConfig,
    pub model: &'a FoldModel,
    pub simulate: Option<Backend>,
    pub progress: &'a Reporter<'a>,
    /// Shapes of the target, for the progress's [`ChainStep`].
    pub shapes: usize,
}

impl Context<'_> {
    /// Tells the progress that chain `chain` (from 0) of `chains` for `piece` of shape `shape`
    /// (from 0) is predicted or designed next.
    pub(super) fn at_chain(
        &self,
        shape: usize,
        piece: &Target,
        (chain, chains): (usize, usize),
        designed: bool,
    ) {
        self.progress.at_chain(ChainStep {
            shape: shape + 1,
            shapes: self.shapes,
            piece: piece.name().to_string(),
            chain: chain + 1,
            chains,
            designed,
        });
    }
}

/// One chain count tried for a shape.
#[derive(Clone, Debug, Serialize)]
pub struct Attempt {
    pub chains: usize,
    /// The magnet force of every chain cut from the shape, N; absent for one chain, whose design
    /// chooses its own.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub magnet_force_n: Option<f64>,
    /// Pieces whose chain walks a stroke twice.
    pub doubling_back: usize,
    /// Pieces too short for a chain of three cells, laid as one or two cells.
    pub laid: usize,
    /// The fold table's prediction of the chains' union against the shape.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub predicted: Option<AssemblyScore>,
    /// The designed chains' union against the shape; absent when this count was not designed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub verified: Option<AssemblyScore>,
    /// Why this count was not designed, or could not be planned.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
}

/// A count tried: what was tried, the predicted chains and, if designed, the designed ones.
struct Rung {
    attempt: Attempt,
    predicted: Vec<Chain>,
    designed: Option<Vec<Chain>>,
}

/// A shape's ladder so far.
#[derive(Default)]
struct Ladder {
    rungs: Vec<Rung>,
    /// Why one chain could not be planned, if it could not.
    error: Option<DesignError>,
    /// A count met both tolerances (designed, or predicted when nothing is simulated).
    done: bool,
    /// No more chains can be cut from the shape.
    exhausted: bool,
    /// Chains chosen before, kept instead of any count: the shape climbs no ladder.
    kept: Option<Chosen>,
}

/// A shape's chosen chains and every count it tried.
pub(super) type Chosen = (Vec<Chain>, Vec<Attempt>);

/// Climbs every shape's ladder, round by round while `max_chains` allows one more chain to a
/// shape that has not met both tolerances; returns every shape's chosen chains and the counts
/// it tried. A shape given chains in `kept` (by shape; missing ones are none) keeps them and
/// climbs nothing.
pub(super) fn climb(
    context: &Context,
    shapes: &Shapes,
    max_chains: usize,
    mut kept: Vec<Option<Chosen>>,
) -> Result<Vec<Chosen>, DesignError> {
    kept.resize_with(shapes.parts.len(), || None);
    let mut ladders: Vec<Ladder> = kept
        .into_iter()
        .map(|kept| Ladder {
            done: kept.is_some(),
            kept,
            ..Ladder::default()
        })
        .collect();
    let held: usize = ladders
        .iter()
        .map(|l| l.kept.as_ref().map_or(1, |(chains, _)| chains.len()))
        .sum();
    let mut budget = max_chains.saturating_sub(held);
    for (shape, ladder) in ladders.iter_mut().enumerate() {
        if ladder.kept.is_none() {
            step(context, shapes, shape, ladder, budget > 0)?;
        }
    }
    loop {
        let mut climbed = false;
        for (shape, ladder) in ladders.iter_mut().enumerate() {
            if budget == 0 || ladder.done || ladder.exhausted {
                continue;
            }
            if step(context, shapes, shape, ladder, budget > 1)? {
                budget -= 1;
                climbed = true;
            }
        }
        if !climbed {
            break;
        }
    }
    ladders
        .into_iter()
        .enumerate()
        .map(|(shape, ladder)| choose(context, shapes, shape, ladder))
        .collect()
}

/// Tries the ladder's next count: plans and predicts it, and designs it unless the prediction
/// clearly misses and `more` says a larger count may follow. Returns whether the count could be
/// planned.
fn step(
    context: &Context,
    shapes: &Shapes,
    shape: usize,
    ladder: &mut Ladder,
    more: bool,
) -> Result<bool, DesignError> {
    let chains = ladder.rungs.len() + 1;
    let target = &shapes.parts[shape].target;
    let planned = if chains == 1 {
        one_chain(context, shape, target).map(Some)
    } else {
        cut(context, shape, target, chains).map(|c| c.map(|c| cut_rung(chains, c)))
    };
    let mut rung = match planned {
        Ok(Some(rung)) => rung,
        Ok(None) => {
            ladder.exhausted = true;
            return Ok(false);
        }
        Err(e) if chains == 1 => {
            let rung = refused(chains, &e);
            ladder.error = Some(e);
            rung
        }
        Err(e) => return Err(e),
    };
    let predicted = rung.attempt.predicted.clone();
    let worth = predicted.as_ref().is_some_and(|p| {
        p.within_tolerances || near_tolerance(context.cfg, (p.hausdorff_pitch, p.iou))
    });
    match (context.simulate, predicted) {
        (None, Some(p)) => ladder.done = p.within_tolerances,
        (Some(backend), Some(_)) if worth || !more => {
            let designed = realize(context, &rung.predicted, backend)?;
            let score = rung_score(context.cfg, &designed, target)?;
            ladder.done = score.within_tolerances;
            rung.attempt.verified = Some(score);
            rung.designed = Some(designed);
        }
        (Some(_), Some(_)) => {
            rung.attempt.note =
                Some("predicted to miss by more than the unsure margin: not designed".into());
        }
        (_, None) => {}
    }
    ladder.rungs.push(rung);
    Ok(true)
}

/// A count that could not be planned: its reason as the attempt's note.
fn refused(chains: usize, e: &DesignError) -> Rung {
    Rung {
        attempt: Attempt {
            chains,
            magnet_force_n: None,
            doubling_back: 0,
            laid: 0,
            predicted: None,
            verified: None,
            note: Some(e.to_string()),
        },
        predicted: Vec::new(),
        designed: None,
    }
}

/// The shape as one chain, predicted; a blob too short for a chain of three cells (the dot of an
/// i, whose centreline is a point or a stub) has one or two cells laid on it, as a short piece
/// has, of its design pitch if it has one, else of its stroke width.
fn one_chain(context: &Context, shape: usize, target: &Target) -> Result<Rung, DesignError> {
    let cfg = context.cfg;
    let graph = target.centreline_graph();
    let short = target
        .stroke_width()
        .map(|width| target.design_pitch().unwrap_or(width))
        .filter(|&pitch| graph.edges.is_empty() || is_short(graph.total_length(), pitch));
    let fold = match short {
        Some(pitch) => ChainFold::Laid(Box::new(lay(
            target,
            pitch,
            cfg.forces_searched()[0],
            cfg,
            None,
        )?)),
        None => {
            context.at_chain(shape, target, (0, 1), false);
            ChainFold::Predicted(Box::new(predict(
                target,
                cfg,
                context.model,
                context.progress,
            )?))
        }
    };
    let chain = Chain {
        shape,
        target: target.clone(),
        cfg: cfg.clone(),
        fold,
    };
    let laid = usize::from(matches!(chain.fold, ChainFold::Laid(_)));
    let doubling_back = usize::from(target.chain_path().is_ok_and(|p| !p.retraced().is_empty()));
    Ok(Rung {
        attempt: Attempt {
            chains: 1,
            magnet_force_n: None,
            doubling_back: doubling_back * (1 - laid),
            laid,
            predicted: Some(rung_score(cfg, std::slice::from_ref(&chain), target)?),
            verified: None,
            note: None,
        },
        predicted: vec![chain],
        designed: None,
    })
}

/// A cut's rung: its chains predicted, none designed yet.
fn cut_rung(chains: usize, cut: Cut) -> Rung {
    let laid = cut
        .chains
        .iter()
        .filter(|c| matches!(c.fold, ChainFold::Laid(_)))
        .count();
    Rung {
        attempt: Attempt {
            chains,
            magnet_force_n: Some(cut.magnet_force_n),
            doubling_back: cut.doubling_back,
            laid,
            predicted: Some(cut.score),
            verified: None,
            note: None,
        },
        predicted: cut.chains,
        designed: None,
    }
}

/// The predicted chains designed and verified on `backend` (laid ones simulated).
fn realize(
    context: &Context,
    predicted: &[Chain],
    backend: Backend,
) -> Result<Vec<Chain>, DesignError> {
    predicted
        .iter()
        .enumerate()
        .map(|(k, c)| {
            context.at_chain(c.shape, &c.target, (k, predicted.len()), true);
            let fold = match &c.fold {
                ChainFold::Laid(laid) => ChainFold::Laid(Box::new(lay(
                    &c.target,
                    laid.layout.pitch,
                    laid.sequence.magnet_force_n,
                    &c.cfg,
                    Some(backend),
                )?)),
                _ => ChainFold::Designed(Box::new(design(
                    &c.target,
                    &c.cfg,
                    context.model,
                    backend,
                    context.progress,
                )?)),
            };
            Ok(Chain { fold, ..c.clone() })
        })
        .collect()
}

/// The union of a shape's chains against it: a single chain's own score, or several placed at
/// their best common scale.
pub(super) fn rung_score(
    cfg: &DesignConfig,
    chains: &[Chain],
    target: &Target,
) -> Result<AssemblyScore, DesignError> {
    if let [chain] = chains {
        let s = chain.fold.score();
        return Ok(AssemblyScore {
            cells: s.centers_target.len(),
            pitch_target: chain.fold.layout().pitch,
            hausdorff_pitch: s.hausdorff_pitch,
            hausdorff_farthest_target: s.hausdorff_farthest_target,
            iou: s.iou,
            deepest_uncovered: s.deepest_uncovered,
            overlap: None,
            within_tolerances: cfg.within_tolerance(s.hausdorff_pitch, s.iou),
        });
    }
    let refs: Vec<(&Chain, [f64; 2])> = chains.iter().map(|c| (c, [0.0, 0.0])).collect();
    Ok(at_best_common_scale(&refs, target, cfg)?.2)
}

/// A shape's chosen chains: the fewest designed that meet both tolerances, else the best
/// designed; when nothing is simulated, the same of the predictions. A shape none of whose counts
/// was designed has its best predicted count designed now.
fn choose(
    context: &Context,
    shapes: &Shapes,
    shape: usize,
    mut ladder: Ladder,
) -> Result<Chosen, DesignError> {
    if let Some(kept) = ladder.kept {
        return Ok(kept);
    }
    let cfg = context.cfg;
    let pick = |rungs: &[Rung], score: &dyn Fn(&Rung) -> Option<AssemblyScore>| {
        let scored: Vec<(usize, AssemblyScore)> = rungs
            .iter()
            .enumerate()
            .filter_map(|(i, r)| Some((i, score(r)?)))
            .collect();
        scored
            .iter()
            .find(|(_, s)| s.within_tolerances)
            .or_else(|| {
                scored
                    .iter()
                    .reduce(|a, b| if better(&b.1, &a.1, cfg) { b } else { a })
            })
            .map(|(i, _)| *i)
    };
    let verified = |r: &Rung| r.attempt.verified.clone();
    let predicted = |r: &Rung| r.attempt.predicted.clone();
    let Some(backend) = context.simulate else {
        let Some(i) = pick(&ladder.rungs, &predicted) else {
            return Err(no_chain(ladder));
        };
        let chains = ladder.rungs[i].predicted.clone();
        return Ok((chains, attempts(ladder)));
    };
    if pick(&ladder.rungs, &verified).is_none() {
        let Some(i) = pick(&ladder.rungs, &predicted) else {
            return Err(no_chain(ladder));
        };
        let target = &shapes.parts[shape].target;
        let designed = realize(context, &ladder.rungs[i].predicted, backend)?;
        let rung = &mut ladder.rungs[i];
        rung.attempt.verified = Some(rung_score(cfg, &designed, target)?);
        rung.attempt.note = None;
        rung.designed = Some(designed);
    }
    let i = pick(&ladder.rungs, &verified).expect("a count was designed");
    let chains = ladder.rungs[i].designed.clone().expect("designed");
    Ok((chains, attempts(ladder)))
}

fn attempts(ladder: Ladder) -> Vec<Attempt> {
    ladder.rungs.into_iter().map(|r| r.attempt).collect()
}

/// The error of a shape no count of which could be planned: why one chain could not.
fn no_chain(ladder: Ladder) -> DesignError {
    ladder
        .error
        .unwrap_or_else(|| DesignError::Qp("no chain could be planned".into()))
}
