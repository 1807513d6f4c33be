//! The study of the model's free parameters: each candidate model (simulation parameters and a
//! calibration window) is calibrated on its own, then folds the paper's extreme cells (two and
//! three max_soft cells, two and three max_stiff cells) at several magnet forces, and is set
//! against the paper's numbers (Fig. 4c, Fig. S3b) at the force where softness moves alpha most.
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::calibration::{pressure_constant_for, Window};
use super::sweep::chain;
use crate::sim::{fold, Backend, FoldDirection, SimConfig, SimError, SoftnessPreset};

/// The paper's simulated numbers the candidates are scored against.
pub mod paper {
    /// Alpha of three max_soft cells, deg (Fig. S3b's lowest).
    pub const ALPHA_MAX_SOFT_DEG: f64 = 87.0;
    /// Alpha of three max_stiff cells, deg (Fig. S3b's highest).
    pub const ALPHA_MAX_STIFF_DEG: f64 = 148.0;
    /// Contact fraction of two max_soft cells at 1.5 N (Fig. 4c).
    pub const CONTACT_MAX_SOFT: f64 = 1.0;
    /// Contact fraction of two max_stiff cells at 1.5 N (Fig. 4c).
    pub const CONTACT_MAX_STIFF: f64 = 0.55;
    /// The magnet force with the widest range over softness, N.
    pub const WIDEST_RANGE_FORCE_N: f64 = 1.5;
}

/// A study: the magnet forces and the candidate models.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Study {
    /// Magnet forces every candidate folds at, N.
    pub forces_n: Vec<f64>,
    pub candidates: Vec<Candidate>,
}

/// A candidate model.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Candidate {
    pub name: String,
    /// Simulation parameters (unset fields take the defaults; every fold runs until settled).
    #[serde(default, deserialize_with = "crate::input::object")]
    pub sim: SimConfig,
    /// The calibration window its presets are calibrated in.
    #[serde(default, deserialize_with = "crate::input::object")]
    pub window: Window,
}

/// The four folds of a candidate at one magnet force.
#[derive(Clone, Debug, Serialize)]
pub struct ForceResult {
    pub magnet_force_n: f64,
    pub contact_max_soft_pair: f64,
    pub contact_max_stiff_pair: f64,
    pub alpha_max_soft_deg: f64,
    pub alpha_max_stiff_deg: f64,
}

/// A candidate's calibration, folds and score.
#[derive(Clone, Debug, Serialize)]
pub struct CandidateResult {
    pub candidate: Candidate,
    /// Pressure constants of max_soft and max_stiff in its window, N.
    pub max_soft_pressure_constant: f64,
    pub max_stiff_pressure_constant: f64,
    pub forces: Vec<ForceResult>,
    /// The force with the widest range of alpha between max_stiff and max_soft, N.
    pub widest_alpha_range_force_n: f64,
}

impl CandidateResult {
    /// The folds at the force of widest alpha range.
    pub fn at_widest(&self) -> &ForceResult {
        self.forces
            .iter()
            .find(|f| f.magnet_force_n == self.widest_alpha_range_force_n)
            .expect("the widest force is one of the forces")
    }
}

/// Calibrates and folds every candidate (folds in parallel; `tick` once per fold).
pub fn run(study: &Study, tick: &(dyn Fn() + Sync)) -> Result<Vec<CandidateResult>, SimError> {
    let calibrated = study
        .candidates
        .par_iter()
        .map(|c| {
            Ok((
                pressure_constant_for(SoftnessPreset::MaxSoft.paper_softness_m_per_n(), &c.window)?,
                pressure_constant_for(
                    SoftnessPreset::MaxStiff.paper_softness_m_per_n(),
                    &c.window,
                )?,
            ))
        })
        .collect::<Result<Vec<(f64, f64)>, SimError>>()?;
    // Per candidate and force: max_soft pair, max_stiff pair, max_soft triple, max_stiff triple.
    let jobs: Vec<(usize, f64, usize)> = (0..study.candidates.len())
        .flat_map(|c| {
            study
                .forces_n
                .iter()
                .flat_map(move |&f| (0..4).map(move |k| (c, f, k)))
        })
        .collect();
    let values = jobs
        .par_iter()
        .map(|&(c, force, k)| {
            let cfg = SimConfig {
                until_settled: true,
                ..study.candidates[c].sim.clone()
            };
            let pc = if k % 2 == 0 {
                calibrated[c].0
            } else {
                calibrated[c].1
            };
            let directions: &[FoldDirection] = if k < 2 {
                &[FoldDirection::Up]
            } else {
                &[FoldDirection::Up, FoldDirection::Up]
            };
            let model = chain(&vec![pc; directions.len() + 1], directions, force, &cfg)?;
            let outcome = fold(&model, Backend::Fast, &mut |_, _| {})?;
            tick();
            Ok(if k < 2 {
                outcome.contact_fraction[0]
            } else {
                outcome.alpha_deg[0]
            })
        })
        .collect::<Result<Vec<f64>, SimError>>()?;
    let mut results = Vec::with_capacity(study.candidates.len());
    let per_candidate = 4 * study.forces_n.len();
    for (c, candidate) in study.candidates.iter().enumerate() {
        let v = &values[c * per_candidate..(c + 1) * per_candidate];
        let forces: Vec<ForceResult> = study
            .forces_n
            .iter()
            .enumerate()
            .map(|(i, &f)| ForceResult {
                magnet_force_n: f,
                contact_max_soft_pair: v[4 * i],
                contact_max_stiff_pair: v[4 * i + 1],
                alpha_max_soft_deg: v[4 * i + 2],
                alpha_max_stiff_deg: v[4 * i + 3],
            })
            .collect();
        let widest = forces
            .iter()
            .max_by(|a, b| {
                (a.alpha_max_stiff_deg - a.alpha_max_soft_deg)
                    .total_cmp(&(b.alpha_max_stiff_deg - b.alpha_max_soft_deg))
            })
            .map_or(f64::NAN, |f| f.magnet_force_n);
        results.push(CandidateResult {
            candidate: candidate.clone(),
            max_soft_pressure_constant: calibrated[c].0,
            max_stiff_pressure_constant: calibrated[c].1,
            forces,
            widest_alpha_range_force_n: widest,
        });
    }
    Ok(results)
}
