//! The evolutionary search over fold directions, softness and the number of cells, scored by the
//! fold table's forward model. Candidates are scored in parallel; all randomness is drawn in one
//! sequential stream from the seed, so the result does not depend on the number of threads.
use std::ops::Range;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::characterize::sweep::types_for;
use crate::characterize::FoldModel;
use crate::shape::Target;
use crate::sim::{CellSpec, FoldDirection, Sequence, SimConfig, Softness, SoftnessPreset};

use super::directions::choose_directions;
use super::fabrication::nearest_preset_in;
use super::layout::Layout;
use super::placement::{fit_to_layout, Placement};
use super::qp::{assign_softness, QpWeights, SoftnessProblem};
use super::{DesignConfig, DesignError, Reporter, SoftnessMode};

/// One point of the search space.
#[derive(Clone, Debug, PartialEq)]
pub struct Candidate {
    /// Index of its layout.
    pub layout: usize,
    /// Fold direction of every joint.
    pub directions: Vec<FoldDirection>,
    /// ln of every cell's fold-table coordinate: the pressure constant (N) of a paper cell, the
    /// ring stiffness (N/m) of a twin's ([`crate::sim::Model::coordinate_for_softness`]).
    pub log_c: Vec<f64>,
}

impl Candidate {
    /// Its cell sequence, in the `SEQ.json` schema.
    pub fn sequence(&self, mode: SoftnessMode, magnet_force_n: f64, sim: &SimConfig) -> Sequence {
        let cells = types_for(&self.directions)
            .into_iter()
            .zip(&self.log_c)
            .map(|(cell_type, x)| {
                let softness = sim.model.softness_for_coordinate(x.exp());
                let softness = match mode {
                    SoftnessMode::Continuous => Softness::MetresPerNewton(softness),
                    SoftnessMode::Presets => {
                        Softness::Preset(nearest_preset_in(sim.model, softness))
                    }
                };
                CellSpec {
                    cell_type,
                    softness: Some(softness),
                    pressure_constant: None,
                }
            })
            .collect();
        Sequence {
            cells,
            magnet_force_n,
            sim: sim.clone(),
            initial_joint_angles_deg: Vec::new(),
        }
    }
}

/// A candidate's surrogate prediction and score.
#[derive(Clone, Debug)]
pub struct Scored {
    pub candidate: Candidate,
    /// Predicted centres aligned onto the layout's points, target units.
    pub centres_target: Vec<[f64; 2]>,
    /// Target units per simulation metre: the predicted pitch made the layout's pitch, times the
    /// factor (within the design's scale freedom) that fits the layout best.
    pub scale: f64,
    pub rmsd_pitch: f64,
    pub hausdorff_pitch: f64,
    pub iou: f64,
    /// The design's misfit, [`DesignConfig::misfit`].
    pub misfit: f64,
}

/// What the search needs to score and mutate candidates.
pub struct Search<'a> {
    pub model: &'a FoldModel,
    pub layouts: Vec<Layout>,
    pub centreline: Vec<Vec<[f64; 2]>>,
    pub target: &'a Target,
    pub cfg: &'a DesignConfig,
    /// Rest distance between neighbouring cell centres, simulation m.
    pub rest_pitch_m: f64,
}

impl Search<'_> {
    fn bounds(&self) -> (f64, f64) {
        let (lo, hi) = self.model.pressure_constant_range();
        (lo.ln(), hi.ln())
    }

    fn weights(&self) -> QpWeights {
        QpWeights {
            smoothness: self.cfg.qp_smoothness,
            trust: self.cfg.qp_trust,
        }
    }

    /// The allowed ln C nearest to `x`: itself, or in presets mode the nearest preset inside the
    /// table's range.
    fn allowed(&self, x: f64) -> Result<f64, DesignError> {
        match self.cfg.softness {
            SoftnessMode::Continuous => Ok(x),
            SoftnessMode::Presets => {
                let (lo, hi) = self.bounds();
                let mut best = (f64::INFINITY, x);
                for p in SoftnessPreset::ALL {
                    let c = self.cfg.sim.model.preset_coordinate(p)?.ln();
                    if c >= lo - 1e-9 && c <= hi + 1e-9 && (c - x).abs() < best.0 {
                        best = ((c - x).abs(), c);
                    }
                }
                Ok(best.1.clamp(lo, hi))
            }
        }
    }

    /// The QP's softness for `directions` and the turning `required_deg` on `layout`, from
    /// `start`.
    fn fit_softness(
        &self,
        layout: usize,
        required_deg: &[f64],
        directions: &[FoldDirection],
        start: &[f64],
        iterations: usize,
    ) -> Result<Vec<f64>, DesignError> {
        let problem = SoftnessProblem {
            model: self.model,
            bounds: self.bounds(),
            magnet_force_n: self.layouts[layout].magnet_force_n,
            weights: self.weights(),
        };
        let x = assign_softness(&problem, directions, required_deg, start, iterations)?;
        x.into_iter().map(|v| self.allowed(v)).collect()
    }

    /// The seed candidate of a layout: its [`directions`](Self::directions) and their
    /// [`seed_softness`](Self::seed_softness).
    pub fn seed(&self, layout: usize) -> Result<Candidate, DesignError> {
        let directions = self.directions(layout)?;
        let log_c = self.seed_softness(layout, &directions)?;
        Ok(Candidate {
            layout,
            directions,
            log_c,
        })
    }

    /// The directions stage, a layout's seed directions: by dynamic programming over the
    /// joints, the up/down pattern whose best-case turning per cell is closest to the layout's.
    pub fn directions(&self, layout: usize) -> Result<Vec<FoldDirection>, DesignError> {
        let l = &self.layouts[layout];
        choose_directions(self.model, &l.required_deg, l.magnet_force_n)
    }

    /// The QP stage, a layout's seed softness (ln C per cell) for `directions`: the QP's, started
    /// from the middle of the table's range.
    pub fn seed_softness(
        &self,
        layout: usize,
        directions: &[FoldDirection],
    ) -> Result<Vec<f64>, DesignError> {
        let l = &self.layouts[layout];
        let (lo, hi) = self.bounds();
        let start = vec![0.5 * (lo + hi); l.cells()];
        self.fit_softness(
            layout,
            &l.required_deg,
            directions,
            &start,
            self.cfg.qp_iterations,
        )
    }

    /// Predicts a candidate with the fold table and scores it against its layout.
    pub fn score(&self, candidate: Candidate) -> Result<Scored, DesignError> {
        let l = &self.layouts[candidate.layout];
        let c: Vec<f64> = candidate.log_c.iter().map(|x| x.exp()).collect();
        let centres = self.model.predict_centres(
            &c,
            &candidate.directions,
            l.magnet_force_n,
            self.rest_pitch_m,
        )?;
        let length: f64 = centres
            .windows(2)
            .map(|w| ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt())
            .sum();
        let nominal = l.pitch * (centres.len() - 1) as f64 / length;
        let scaled: Vec<[f64; 2]> = centres
            .iter()
            .map(|p| [p[0] * nominal, p[1] * nominal])
            .collect();
        let fit = fit_to_layout(
            &scaled,
            self.cfg.sim.cell_outer_radius() * nominal,
            // Placing every prediction by a search would cost more than the search itself.
            Placement {
                goal: None,
                ..self.cfg.placement()
            },
            l,
            (&self.centreline, self.target),
            false,
        )?;
        Ok(Scored {
            candidate,
            scale: nominal * fit.scale_factor,
            misfit: self
                .cfg
                .misfit(fit.rmsd_pitch, fit.hausdorff_pitch, fit.iou),
            rmsd_pitch: fit.rmsd_pitch,
            hausdorff_pitch: fit.hausdorff_pitch,
            iou: fit.iou,
            centres_target: fit.aligned,
        })
    }

    /// `candidate` with its softness refitted to what its layout asks, corrected by what a
    /// simulation of it folded (`simulated_deg`, per interior cell): `gain` times the
    /// simulation's excess over the fold model at every cell is taken off the turning asked of
    /// the model.
    pub fn corrected(
        &self,
        candidate: &Candidate,
        simulated_deg: &[f64],
        gain: f64,
    ) -> Result<Candidate, DesignError> {
        let predicted = self.predicted_turning(candidate)?;
        let mut required = self.layouts[candidate.layout].required_deg.clone();
        for (i, measured) in simulated_deg.iter().enumerate() {
            required[i + 1] -= gain * (measured - predicted[i + 1]);
        }
        let log_c = self.fit_softness(
            candidate.layout,
            &required,
            &candidate.directions,
            &candidate.log_c,
            self.cfg.qp_iterations,
        )?;
        Ok(Candidate {
            log_c,
            ..candidate.clone()
        })
    }

    /// The fold model's turning at every cell of `candidate`, degrees (0 at the two ends).
    pub fn predicted_turning(&self, candidate: &Candidate) -> Result<Vec<f64>, DesignError> {
        let n = candidate.log_c.len();
        let magnet_force_n = self.layouts[candidate.layout].magnet_force_n;
        let mut turning = vec![0.0; n];
        for (i, w) in candidate.log_c.windows(3).enumerate() {
            let c = [w[0].exp(), w[1].exp(), w[2].exp()];
            turning[i + 1] = self
                .model
                .triple(
                    candidate.directions[i],
                    candidate.directions[i + 1],
                    c,
                    magnet_force_n,
                )?
                .turning_deg;
        }
        Ok(turning)
    }

    /// A mutated copy of `parent`, whose layout is one of `group`.
    fn mutate(
        &self,
        parent: &Candidate,
        group: &Range<usize>,
        rng: &mut ChaCha8Rng,
    ) -> Result<Candidate, DesignError> {
        let mut child = parent.clone();
        let n = child.log_c.len();
        let (lo, hi) = self.bounds();
        match rng.random_range(0..4) {
            // Re-plan on a neighbouring layout (another path trim or number of cells).
            0 if group.len() > 1 => {
                let layout = if child.layout == group.start {
                    group.start + 1
                } else if child.layout + 1 == group.end || rng.random_bool(0.5) {
                    child.layout - 1
                } else {
                    child.layout + 1
                };
                return self.seed(layout);
            }
            // Turn one fold over and refit the softness.
            1 if n > 2 => {
                let j = rng.random_range(0..n - 1);
                child.directions[j] = match child.directions[j] {
                    FoldDirection::Up => FoldDirection::Down,
                    FoldDirection::Down => FoldDirection::Up,
                };
                child.log_c = self.fit_softness(
                    child.layout,
                    &self.layouts[child.layout].required_deg,
                    &child.directions,
                    &child.log_c,
                    2,
                )?;
            }
            // Nudge the softness of a few cells.
            _ => {
                for _ in 0..rng.random_range(1..=3) {
                    let i = rng.random_range(0..n);
                    let step = (hi - lo) * rng.random_range(-0.25..0.25);
                    child.log_c[i] = self.allowed((child.log_c[i] + step).clamp(lo, hi))?;
                }
            }
        }
        Ok(child)
    }

    /// Runs the search over the layouts of `group` (one magnet force's) and returns the best
    /// distinct candidates, best first; `progress` is told of every generation, and stops the
    /// search once cancelled.
    pub fn run(
        &self,
        group: Range<usize>,
        progress: &Reporter,
    ) -> Result<Vec<Scored>, DesignError> {
        let mut rng = ChaCha8Rng::seed_from_u64(self.cfg.seed);
        let mut population: Vec<Candidate> = group
            .clone()
            .map(|l| self.seed(l))
            .collect::<Result<_, _>>()?;
        while population.len() < self.cfg.population {
            let parent = population[rng.random_range(0..group.len())].clone();
            population.push(self.mutate(&parent, &group, &mut rng)?);
        }
        let mut scored = self.score_all(population)?;
        for _ in 0..self.cfg.generations {
            // The best half are kept; fewer when the dedup left fewer distinct candidates (in
            // presets mode a small population's mutations often coincide).
            scored.truncate((self.cfg.population / 2).max(1));
            let elites = scored.len();
            let mut children = Vec::with_capacity(self.cfg.population - elites);
            while elites + children.len() < self.cfg.population {
                let parent = &scored[rng.random_range(0..elites)].candidate;
                children.push(self.mutate(parent, &group, &mut rng)?);
            }
            scored.extend(self.score_all(children)?);
            sort_and_dedup(&mut scored);
            progress.generation_done()?;
        }
        Ok(scored)
    }

    fn score_all(&self, candidates: Vec<Candidate>) -> Result<Vec<Scored>, DesignError> {
        let mut scored = candidates
            .into_par_iter()
            .map(|c| self.score(c))
            .collect::<Result<Vec<_>, _>>()?;
        sort_and_dedup(&mut scored);
        Ok(scored)
    }
}

/// Best first; exact duplicates removed (the sort is stable, so ties keep their order).
fn sort_and_dedup(scored: &mut Vec<Scored>) {
    scored.sort_by(|a, b| a.misfit.total_cmp(&b.misfit));
    scored.dedup_by(|a, b| a.candidate == b.candidate);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::{plan_layouts, Reporter};

    /// The best misfit of `search` after each of `generations` generations: every run is the
    /// same random stream, so a run of g + 1 generations continues the run of g.
    fn best_per_generation(target: &Target, cfg: &DesignConfig, generations: usize) -> Vec<f64> {
        let model = FoldModel::builtin().unwrap();
        (0..=generations)
            .map(|g| {
                let cfg = DesignConfig {
                    generations: g,
                    ..cfg.clone()
                };
                let search = Search {
                    model,
                    layouts: plan_layouts(target, &cfg).unwrap(),
                    centreline: target.centreline_polylines(),
                    target,
                    cfg: &cfg,
                    rest_pitch_m: cfg.sim.rest_pitch(),
                };
                let group = 0..search.layouts.len() / cfg.forces_searched().len();
                let ranked = search.run(group, &Reporter::silent()).unwrap();
                assert!(ranked.windows(2).all(|w| w[0].misfit <= w[1].misfit));
                assert!(ranked
                    .iter()
                    .enumerate()
                    .all(|(i, a)| ranked[..i].iter().all(|b| b.candidate != a.candidate)));
                ranked[0].misfit
            })
            .collect()
    }

    /// Elitism: the best half of every generation survives into the next, so the best misfit
    /// never gets worse. In presets mode the mutations of the arc's four layouts coincide so
    /// often that fewer distinct candidates than half a population of 12 are left to keep
    /// (measured: 5 after 8 generations): they are all kept.
    #[test]
    fn the_best_candidate_survives_every_generation() {
        let target = Target::load("arc").unwrap();
        for (softness, population) in [(SoftnessMode::Presets, 12), (SoftnessMode::Continuous, 6)] {
            let cfg = DesignConfig {
                softness,
                population,
                magnet_forces_n: Some(vec![1.5]),
                max_cells: 8,
                ..DesignConfig::default()
            };
            let best = best_per_generation(&target, &cfg, 6);
            assert!(
                best.windows(2).all(|w| w[1] <= w[0]),
                "{softness:?}: {best:?}"
            );
        }
    }
}
