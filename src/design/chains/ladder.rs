//! A shape's ladder of chain counts: one chain as [`design`] designs it, then the shape cut into
//! two, three, ... pieces while the assembly's budget of chains lasts. Each count is predicted by
//! the fold table first and designed unless the prediction clearly misses; the first designed
//! count within both tolerances whose fabricated copies the fold table expects within them at
//! `target_success` ends the ladder (a count whose chains overlap deeply expects none). Where none
//! does, the count within both tolerances with the highest expected success is chosen, else the
//! best fit.
use serde::Serialize;

use crate::characterize::FoldModel;
use crate::shape::{Shapes, Target};
use crate::sim::Backend;

use super::super::predict::{near_tolerance, predict};
use super::super::{design, ChainStep, DesignConfig, DesignError, Reporter};
use super::cut::{cut, Cut};
use super::laid::{is_short, lay};
use super::rung::{meets, ranked_success, rung_success, rung_union};
use super::score::{better, AssemblyScore};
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
    /// The design's parameters and fold table, as a rung's success is estimated with them.
    fn tables(&self) -> (&DesignConfig, &FoldModel) {
        (self.cfg, self.model)
    }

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
    /// The fold table's estimate of the fraction of the predicted chains' fabricated copies whose
    /// union meets both tolerances against the shape; absent where the prediction misses one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub predicted_success: Option<f64>,
    /// The designed chains' union against the shape; absent when this count was not designed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub verified: Option<AssemblyScore>,
    /// The same estimate for the designed chains; absent where they miss a tolerance or were not
    /// designed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub verified_success: Option<f64>,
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
    /// A count met both tolerances at the target success (designed, or predicted when nothing
    /// is simulated).
    done: bool,
    /// No more chains can be cut from the shape.
    exhausted: bool,
    /// Chains chosen before, kept instead of any count: the shape climbs no ladder.
    kept: Option<Chosen>,
}

/// A shape's chosen chains and every count it tried.
pub(super) type Chosen = (Vec<Chain>, Vec<Attempt>);

/// Climbs every shape's ladder, round by round while `max_chains` allows one more chain to a
/// shape that has not met both tolerances at the target success; returns every shape's chosen
/// chains and the counts it tried. A shape given chains in `kept` (by shape; missing ones are
/// none) keeps them and climbs nothing.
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
        cut(context, shape, target, chains).and_then(|c| {
            c.map(|c| cut_rung(context, (chains, target), c))
                .transpose()
        })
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
        (None, Some(p)) => ladder.done = meets(context.cfg, &p, rung.attempt.predicted_success),
        (Some(backend), Some(_)) if worth || !more => {
            verify_rung(context, &mut rung, target, backend)?
        }
        (Some(_), Some(_)) => {
            rung.attempt.note =
                Some("predicted to miss by more than the unsure margin: not designed".into());
        }
        (_, None) => {}
    }
    ladder.done |= rung
        .attempt
        .verified
        .as_ref()
        .is_some_and(|v| meets(context.cfg, v, rung.attempt.verified_success));
    ladder.rungs.push(rung);
    Ok(true)
}

/// Designs and verifies a rung's predicted chains on `backend`, with their score and the fold
/// table's estimate of their success.
fn verify_rung(
    context: &Context,
    rung: &mut Rung,
    target: &Target,
    backend: Backend,
) -> Result<(), DesignError> {
    let designed = realize(context, &rung.predicted, backend)?;
    let union = rung_union(context.cfg, &designed, target)?;
    rung.attempt.verified_success = rung_success(context.tables(), &designed, target, &union)?;
    rung.attempt.verified = Some(union.score);
    rung.attempt.note = None;
    rung.designed = Some(designed);
    Ok(())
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
            predicted_success: None,
            verified: None,
            verified_success: None,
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
    let chains = std::slice::from_ref(&chain);
    let union = rung_union(cfg, chains, target)?;
    let predicted_success = rung_success(context.tables(), chains, target, &union)?;
    Ok(Rung {
        attempt: Attempt {
            chains: 1,
            magnet_force_n: None,
            doubling_back: doubling_back * (1 - laid),
            laid,
            predicted: Some(union.score),
            predicted_success,
            verified: None,
            verified_success: None,
            note: None,
        },
        predicted: vec![chain],
        designed: None,
    })
}

/// A cut's rung: its chains predicted, with the fold table's estimate of their success, none
/// designed yet.
fn cut_rung(
    context: &Context,
    (chains, target): (usize, &Target),
    cut: Cut,
) -> Result<Rung, DesignError> {
    let laid = cut
        .chains
        .iter()
        .filter(|c| matches!(c.fold, ChainFold::Laid(_)))
        .count();
    let predicted_success = rung_success(context.tables(), &cut.chains, target, &cut.union)?;
    Ok(Rung {
        attempt: Attempt {
            chains,
            magnet_force_n: Some(cut.magnet_force_n),
            doubling_back: cut.doubling_back,
            laid,
            predicted: Some(cut.union.score),
            predicted_success,
            verified: None,
            verified_success: None,
            note: None,
        },
        predicted: cut.chains,
        designed: None,
    })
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

/// A shape's chosen chains: the fewest designed that meet both tolerances at the target success,
/// else of those within both tolerances the one of the highest expected success (the fewest
/// chains on a tie), else the best designed; when nothing is simulated, the same of the
/// predictions. A shape none of whose counts was designed has its best predicted count designed
/// now.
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
    let Some(backend) = context.simulate else {
        let Some(i) = pick(cfg, &ladder.rungs, Of::Predicted) else {
            return Err(no_chain(ladder));
        };
        let chains = ladder.rungs[i].predicted.clone();
        return Ok((chains, attempts(ladder)));
    };
    if pick(cfg, &ladder.rungs, Of::Verified).is_none() {
        let Some(i) = pick(cfg, &ladder.rungs, Of::Predicted) else {
            return Err(no_chain(ladder));
        };
        let target = &shapes.parts[shape].target;
        verify_rung(context, &mut ladder.rungs[i], target, backend)?;
    }
    let i = pick(cfg, &ladder.rungs, Of::Verified).expect("a count was designed");
    let chains = ladder.rungs[i].designed.clone().expect("designed");
    Ok((chains, attempts(ladder)))
}

/// Which of a count's unions, with its expected success, [`pick`] ranks.
#[derive(Clone, Copy)]
enum Of {
    Predicted,
    Verified,
}

impl Of {
    fn scored(self, rung: &Rung) -> Option<(&AssemblyScore, Option<f64>)> {
        let a = &rung.attempt;
        match self {
            Of::Predicted => Some((a.predicted.as_ref()?, a.predicted_success)),
            Of::Verified => Some((a.verified.as_ref()?, a.verified_success)),
        }
    }
}

/// The count [`choose`] takes, by the unions `of` says: the first that meets both tolerances at
/// the target success, else the one of the highest expected success (the first on a tie), else
/// the best fit; `None` when no count has such a union.
fn pick(cfg: &DesignConfig, rungs: &[Rung], of: Of) -> Option<usize> {
    let scored: Vec<(usize, &AssemblyScore, Option<f64>)> = rungs
        .iter()
        .enumerate()
        .filter_map(|(i, r)| of.scored(r).map(|(s, success)| (i, s, success)))
        .collect();
    let most_successful = || {
        scored
            .iter()
            .filter_map(|&(i, s, success)| Some((i, ranked_success(s, success)?)))
            .reduce(|a, b| if b.1 > a.1 { b } else { a })
            .map(|(i, _)| i)
    };
    let best_fit = || {
        scored
            .iter()
            .reduce(|a, b| if better(b.1, a.1, cfg) { b } else { a })
            .map(|&(i, ..)| i)
    };
    scored
        .iter()
        .find(|&&(_, s, success)| meets(cfg, s, success))
        .map(|&(i, ..)| i)
        .or_else(most_successful)
        .or_else(best_fit)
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
