//! A design (or prediction) of several chains folded anew, as `softfold simulate design.json`
//! and `softfold.simulate(assembly)` fold it: every chain from the straight chain, with the same
//! settings; each laid where the assembly lays it (the rigid motion of its simulated centres, at
//! the assembly's scale, that best fits its `placed` centres: the design's `pose` for the fold it
//! was designed with); and their union scored against the whole target as the design's
//! `verification` scores it.
use std::ops::ControlFlow;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;
use serde::Serialize;
use serde_json::Value;

use crate::shape::{kabsch, RigidMotion, Shapes, Target};
use crate::sim::run::{planned_steps, simulate, SimOverrides, Simulated};
use crate::sim::{Backend, FoldReport, SimError};

use super::super::DesignConfig;
use super::read::{read_chains, ChainSequence};
use super::report::Pose;
use super::score::{score_cells, AssemblyScore, ChainCells};

/// The chains of a design of several chains, read for folding, and what scoring their assembly
/// needs (or why it cannot be scored).
pub struct ChainsToFold {
    chains: Vec<ChainSequence>,
    scoring: Result<Scoring, String>,
}

/// What the union of the folded chains is scored against, as the design scored it.
struct Scoring {
    whole: Target,
    /// The design's assembly pitch, target units: the unit of its Hausdorff distance.
    pitch: f64,
    cfg: DesignConfig,
}

/// How every chain is folded.
#[derive(Clone, Debug)]
pub struct FoldSettings {
    pub overrides: SimOverrides,
    pub backend: Backend,
    /// Frames kept of each chain's fold (for an animation), about this many; none when absent.
    pub frames: Option<usize>,
}

/// Every chain folded, laid and scored.
pub struct FoldedAssembly {
    pub chains: Vec<ChainSequence>,
    pub folded: Vec<Simulated>,
    /// Every chain laid where the assembly lays it and their union scored, or why not.
    pub laid: Result<LaidAssembly, String>,
}

/// The folded chains where the assembly lays them, and their union's score.
pub struct LaidAssembly {
    pub chains: Vec<LaidChain>,
    pub score: AssemblyScore,
    whole: Target,
}

/// One folded chain where the assembly lays it.
pub struct LaidChain {
    /// From its simulated centres scaled by the assembly's scale to the whole target's world
    /// frame (y up).
    pub motion: RigidMotion,
    /// Its cell centres in the whole target's world frame.
    pub centres_whole: Vec<[f64; 2]>,
    /// Its cells' outer radius, target units.
    pub radius: f64,
}

impl ChainsToFold {
    /// The chains of `text`, or `None` when it is not a design of several chains (a SEQ.json, or
    /// a design of one chain). A design whose target cannot be loaded again still folds; its
    /// assembly is then not scored.
    pub fn read(text: &str) -> Result<Option<Self>, SimError> {
        let Some(chains) = read_chains(text)? else {
            return Ok(None);
        };
        let value: Value =
            serde_json::from_str(text).map_err(|e| SimError::InvalidSequence(e.to_string()))?;
        Ok(Some(Self {
            chains,
            scoring: Scoring::of(&value),
        }))
    }

    pub fn chains(&self) -> &[ChainSequence] {
        &self.chains
    }

    /// Steps the folds of every chain may take together (a fold until settled may stop sooner).
    pub fn planned_steps(&self, overrides: &SimOverrides) -> Result<usize, SimError> {
        self.chains.iter().try_fold(0, |sum, c| {
            Ok(sum + planned_steps(&overrides.apply(c.sequence.clone()).model()?))
        })
    }

    /// Folds every chain as `settings` say, on the current thread pool's threads, each with
    /// the library's repeat at more substeps when it goes unstable; `on_steps` sees the steps
    /// of all chains counted together, one call a step, and may break the folds
    /// ([`SimError::Cancelled`]). The first chain that fails, in order, gives the error.
    pub fn fold(
        self,
        settings: &FoldSettings,
        on_steps: &(dyn Fn(usize) -> ControlFlow<()> + Sync),
    ) -> Result<FoldedAssembly, SimError> {
        let done = AtomicUsize::new(0);
        let folds: Vec<Result<Simulated, SimError>> = self
            .chains
            .par_iter()
            .map(|chain| {
                let sequence = settings.overrides.apply(chain.sequence.clone());
                let planned = planned_steps(&sequence.model()?);
                let frame_every = settings.frames.map(|n| (planned / n.max(1)).max(1));
                simulate(sequence, settings.backend, frame_every, &mut |_| {
                    on_steps(done.fetch_add(1, Ordering::Relaxed) + 1)
                })
            })
            .collect();
        let folded = folds.into_iter().collect::<Result<Vec<_>, _>>()?;
        let laid = self
            .scoring
            .and_then(|scoring| scoring.lay(&self.chains, &folded));
        Ok(FoldedAssembly {
            chains: self.chains,
            folded,
            laid,
        })
    }
}

impl Scoring {
    /// The whole target (loaded again by its name), pitch and tolerances of the design `value`.
    fn of(value: &Value) -> Result<Self, String> {
        let field = |path: &[&str]| {
            path.iter()
                .try_fold(value, |v, k| v.get(k))
                .ok_or_else(|| format!("the design has no {}", path.join(".")))
        };
        let name = field(&["target", "name"])?
            .as_str()
            .ok_or("the design's target.name is not a name")?;
        let pitch = field(&["verification", "pitch_target"])?
            .as_f64()
            .filter(|p| p.is_finite() && *p > 0.0)
            .ok_or("the design's verification.pitch_target is not a positive number")?;
        let cfg: DesignConfig = serde_json::from_value(field(&["parameters"])?.clone())
            .map_err(|e| format!("the design's parameters: {e}"))?;
        let shapes = Shapes::load(name)
            .map_err(|e| format!("its target {name:?} cannot be loaded again: {e}"))?;
        let designed = field(&["target", "shapes"])?.as_array().map_or(0, Vec::len);
        if shapes.parts.len() != designed {
            return Err(format!(
                "its target {name:?} now has {} shapes, the design {designed}",
                shapes.parts.len()
            ));
        }
        Ok(Self {
            whole: shapes.whole,
            pitch,
            cfg,
        })
    }

    /// Every folded chain laid onto its `placed` centres, and their union scored.
    fn lay(self, chains: &[ChainSequence], folded: &[Simulated]) -> Result<LaidAssembly, String> {
        let laid = chains
            .iter()
            .zip(folded)
            .enumerate()
            .map(|(k, (chain, fold))| {
                self.lay_chain(chain, fold)
                    .map_err(|e| format!("chain {}: {e}", k + 1))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let score = score_laid(&laid, self.pitch, &self.whole, &self.cfg);
        Ok(LaidAssembly {
            chains: laid,
            score,
            whole: self.whole,
        })
    }

    fn lay_chain(&self, chain: &ChainSequence, fold: &Simulated) -> Result<LaidChain, String> {
        let placed: Vec<[f64; 2]> = chain
            .placed_target
            .as_ref()
            .ok_or("no placed centres")?
            .iter()
            .map(|&p| self.whole.from_source(p))
            .collect();
        lay_fold(fold, chain.scale_target_per_m, &placed)
    }
}

/// The union of `laid` chains against `whole`, its errors in `pitch` (target units).
pub(super) fn score_laid<'a>(
    laid: impl IntoIterator<Item = &'a LaidChain>,
    pitch: f64,
    whole: &Target,
    cfg: &DesignConfig,
) -> AssemblyScore {
    let cells: Vec<ChainCells> = laid
        .into_iter()
        .map(|c| ChainCells {
            centres_whole: &c.centres_whole,
            radius: c.radius,
        })
        .collect();
    score_cells(&cells, pitch, whole, cfg)
}

/// `fold` at `scale` target units per simulation metre, laid onto `placed` (its cells' centres
/// where the assembly lays them, whole target's world frame) by the rigid motion of its centres
/// that best fits them.
pub(super) fn lay_fold(
    fold: &Simulated,
    scale: f64,
    placed: &[[f64; 2]],
) -> Result<LaidChain, String> {
    let scaled: Vec<[f64; 2]> = fold
        .outcome
        .centers
        .iter()
        .map(|c| [c[0] * scale, c[1] * scale])
        .collect();
    let motion = kabsch(&scaled, placed).map_err(|e| e.to_string())?;
    Ok(LaidChain {
        motion,
        centres_whole: scaled.iter().map(|&p| motion.apply(p)).collect(),
        radius: fold.model.cfg.cell_outer_radius() * scale,
    })
}

/// What `softfold simulate design.json --out` writes for several chains.
#[derive(Serialize)]
struct ChainsReport<'a> {
    input: &'a Path,
    /// The union of every folded chain, laid where the assembly lays it, against the whole
    /// target.
    #[serde(skip_serializing_if = "Option::is_none")]
    verification: Option<&'a AssemblyScore>,
    /// Why the assembly is not scored, when it is not.
    #[serde(skip_serializing_if = "Option::is_none")]
    not_scored: Option<&'a str>,
    chains: Vec<ChainReport<'a>>,
}

#[derive(Serialize)]
struct ChainReport<'a> {
    piece: &'a str,
    /// Where this fold is laid, as design.json's `pose`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pose: Option<Pose>,
    /// Its cell centres where it is laid, in the whole target's source frame.
    #[serde(skip_serializing_if = "Option::is_none")]
    centers_target: Option<Vec<[f64; 2]>>,
    #[serde(flatten)]
    fold: FoldReport<'a>,
}

impl FoldedAssembly {
    /// The report of the folds of `input`: pretty JSON, newline-terminated.
    pub fn report_json(&self, input: &Path) -> Result<String, serde_json::Error> {
        let laid = self.laid.as_ref().ok();
        let chains = self
            .chains
            .iter()
            .zip(&self.folded)
            .enumerate()
            .map(|(k, (chain, fold))| {
                let at = laid.map(|l| (&l.chains[k], &l.whole));
                ChainReport {
                    piece: &chain.piece,
                    pose: at.map(|(c, _)| Pose::of(&c.motion)),
                    centers_target: at.map(|(c, whole)| {
                        c.centres_whole
                            .iter()
                            .map(|&p| whole.to_source(p))
                            .collect()
                    }),
                    fold: fold.fold_report(),
                }
            })
            .collect();
        crate::output::pretty_json(&ChainsReport {
            input,
            verification: laid.map(|l| &l.score),
            not_scored: self.laid.as_ref().err().map(String::as_str),
            chains,
        })
    }
}
