//! The cell sequence a user gives (`SEQ.json`), and its resolution into simulated cells.
use std::fmt;

use serde::de::{self, Deserializer, Visitor};
use serde::{Deserialize, Serialize, Serializer};

use super::cell::{
    calibrated_pressure_constant_range, calibrated_softness_range, pressure_constant_for_softness,
    softness_for_pressure_constant, CellType, SoftnessPreset,
};
use super::config::SimConfig;
use super::hardware::check_hardware_softness;
use super::{Model, SimError};
#[cfg(doc)]
use crate::design::report::DesignReport;
use crate::design::report::{DESIGN_FIELDS, PREDICTION_FIELDS};

/// Softness of a cell: one of the paper's presets by name, or a value in m/N.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Softness {
    Preset(SoftnessPreset),
    MetresPerNewton(f64),
}

impl Softness {
    /// The softness of the paper model's cells, m/N.
    pub fn metres_per_newton(self) -> f64 {
        self.metres_per_newton_in(Model::Paper)
    }

    /// The softness in `model`, m/N: a preset is Table S1's value of that model's cells.
    pub fn metres_per_newton_in(self, model: Model) -> f64 {
        match self {
            Softness::Preset(p) => model.preset_softness_m_per_n(p),
            Softness::MetresPerNewton(s) => s,
        }
    }
}

impl Serialize for Softness {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Softness::Preset(p) => s.serialize_str(p.name()),
            Softness::MetresPerNewton(v) => s.serialize_f64(*v),
        }
    }
}

impl<'de> Deserialize<'de> for Softness {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct SoftnessVisitor;
        impl Visitor<'_> for SoftnessVisitor {
            type Value = Softness;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(
                    "a preset name (max_soft, soft, mid, stiff, max_stiff) or a softness in m/N",
                )
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Softness, E> {
                SoftnessPreset::ALL
                    .into_iter()
                    .find(|p| p.name() == v)
                    .map(Softness::Preset)
                    .ok_or_else(|| E::custom(format!("unknown softness preset {v:?}: expected max_soft, soft, mid, stiff or max_stiff")))
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Softness, E> {
                Ok(Softness::MetresPerNewton(v))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Softness, E> {
                Ok(Softness::MetresPerNewton(v as f64))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Softness, E> {
                Ok(Softness::MetresPerNewton(v as f64))
            }
        }
        d.deserialize_any(SoftnessVisitor)
    }
}

/// One cell as written in `SEQ.json`: its magnet type and either a softness or a pressure constant.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellSpec {
    #[serde(rename = "type")]
    pub cell_type: CellType,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub softness: Option<Softness>,
    /// Pressure constant C, N per membrane body at the reference resolution.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pressure_constant: Option<f64>,
}

/// The contents of `SEQ.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sequence {
    pub cells: Vec<CellSpec>,
    /// Force between two connectors in close contact (r = one body diameter), N (default 1.5,
    /// [`DEFAULT_MAGNET_FORCE_N`]).
    #[serde(default = "default_magnet_force_n")]
    pub magnet_force_n: f64,
    /// Overrides of the simulation parameters.
    #[serde(default, deserialize_with = "crate::input::object")]
    pub sim: SimConfig,
    /// Initial bend of every joint, degrees (positive = left; at most 10 in size): the chain is
    /// released from the straight chain with each joint turned so. Empty (the default): straight.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub initial_joint_angles_deg: Vec<f64>,
}

/// The project's magnet force, N: the one at which the two-cell sweep (`softfold characterize
/// pair`, paper Fig. 4b) finds the widest range of contact fraction over softness, and the
/// three-cell sweep the widest range of alpha; 1.5 N, as in the paper's simulator.
pub const DEFAULT_MAGNET_FORCE_N: f64 = 1.5;

/// Most cells a sequence may have: four times the paper's longest chains (16), and what keeps a
/// simulation's memory and time per step bounded (with at most 400 membrane bodies per cell).
pub const MAX_CELLS: usize = 64;

/// Largest pressure constant C a cell may be given, N: 20 times the stiffest calibrated cell's.
/// Far stiffer cells do not fold at all, and their forces, beyond what a step can resolve, stop
/// being finite numbers, which the integrators do not all report.
pub const MAX_PRESSURE_CONSTANT_N: f64 = 1e5;
/// Largest magnet force, N: 40 times the default, and for the same reason.
pub const MAX_MAGNET_FORCE_N: f64 = 100.0;

fn default_magnet_force_n() -> f64 {
    DEFAULT_MAGNET_FORCE_N
}

/// A cell ready to simulate.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Cell {
    pub cell_type: CellType,
    /// Pressure constant C, N per membrane body at the reference resolution; 0 for the hardware
    /// twin's cells, which hold no gas (and then not written).
    #[serde(default, skip_serializing_if = "holds_no_gas")]
    pub pressure_constant: f64,
    /// Softness of the cell, m/N.
    pub softness_m_per_n: f64,
}

fn holds_no_gas(pressure_constant: &f64) -> bool {
    *pressure_constant == 0.0
}

impl Cell {
    /// Its coordinate in a fold table of `model` ([`Model::coordinate_for_softness`]): the
    /// pressure constant of a paper cell as simulated, the ring stiffness of a twin's cell.
    pub fn table_coordinate(&self, model: Model) -> f64 {
        match model {
            Model::Paper => self.pressure_constant,
            Model::Hardware => 1.0 / self.softness_m_per_n,
        }
    }
}

impl CellSpec {
    /// Resolves the softness into a pressure constant of the paper's model; `index` names the
    /// cell in errors.
    pub fn resolve(&self, index: usize) -> Result<Cell, SimError> {
        self.resolve_for(index, Model::Paper)
    }

    /// Resolves the cell for `model`: a paper cell's softness into its pressure constant, a
    /// twin's softness checked against the fabricable range (a twin's cell has no pressure
    /// constant). `index` names the cell in errors.
    pub fn resolve_for(&self, index: usize, model: Model) -> Result<Cell, SimError> {
        let bad = |why: String| SimError::InvalidSequence(format!("cell {index}: {why}"));
        if model == Model::Hardware {
            return self.resolve_hardware(index);
        }
        let (pressure_constant, softness_m_per_n) = match (self.softness, self.pressure_constant) {
            (Some(_), Some(_)) => {
                return Err(bad(
                    "give either softness or pressure_constant, not both".into()
                ))
            }
            (None, None) => return Err(bad("needs a softness or a pressure_constant".into())),
            (Some(s), None) => {
                let v = s.metres_per_newton();
                if !(v.is_finite() && v > 0.0) {
                    return Err(bad(format!(
                        "softness must be a positive number of m/N, got {v:?}"
                    )));
                }
                let c = pressure_constant_for_softness(v).map_err(|e| match e {
                    SimError::InvalidSequence(why) => bad(why),
                    other => other,
                })?;
                (c, v)
            }
            (None, Some(c)) => {
                let least = calibrated_pressure_constant_range().0;
                if !(c.is_finite() && c > 0.0 && c <= MAX_PRESSURE_CONSTANT_N) {
                    return Err(bad(format!(
                        "pressure_constant must be a positive number of N, at most {MAX_PRESSURE_CONSTANT_N:e}, got {c:?}"
                    )));
                }
                if c < least {
                    return Err(bad(format!(
                        "pressure_constant must be at least {least:?} N (the softest calibrated cell, softness {:?} m/N), got {c:?}: a softer cell is outside the calibrated softness range",
                        calibrated_softness_range().1
                    )));
                }
                (c, softness_for_pressure_constant(c))
            }
        };
        Ok(Cell {
            cell_type: self.cell_type,
            pressure_constant,
            softness_m_per_n,
        })
    }

    fn resolve_hardware(&self, index: usize) -> Result<Cell, SimError> {
        let bad = |why: String| SimError::InvalidSequence(format!("cell {index}: {why}"));
        let softness = match (self.softness, self.pressure_constant) {
            (_, Some(_)) => return Err(bad(
                "the hardware model's cells hold no gas: give a softness, not a pressure_constant"
                    .into(),
            )),
            (None, None) => return Err(bad("needs a softness".into())),
            (Some(s), None) => s.metres_per_newton_in(Model::Hardware),
        };
        if !(softness.is_finite() && softness > 0.0) {
            return Err(bad(format!(
                "softness must be a positive number of m/N, got {softness}"
            )));
        }
        check_hardware_softness(softness).map_err(|e| match e {
            SimError::InvalidSequence(why) => bad(why),
            other => other,
        })?;
        Ok(Cell {
            cell_type: self.cell_type,
            pressure_constant: 0.0,
            softness_m_per_n: softness,
        })
    }
}

impl Sequence {
    /// Parses `SEQ.json` text, or a `design.json` ([`DesignReport`], marked by its
    /// `softfold_design` field) or `prediction.json` (marked by `softfold_prediction`), whose
    /// sequence and simulation parameters it takes; the message of an error names the problem.
    /// A key given twice in one object is an error. A `SEQ.json` may name its cell model at the
    /// top (`"model": "hardware"`) as well as in `sim`.
    pub fn from_json(text: &str) -> Result<Self, SimError> {
        let invalid = |e: serde_json::Error| SimError::InvalidSequence(e.to_string());
        crate::input::check_unique_keys(text).map_err(invalid)?;
        let mut value: serde_json::Value = serde_json::from_str(text).map_err(invalid)?;
        move_model_into_sim(&mut value)?;
        let Some(object) = value.as_object() else {
            return Err(SimError::InvalidSequence(
                "a sequence is a JSON object ({\"cells\": [...], ...})".into(),
            ));
        };
        let report = [
            ("softfold_design", "design.json", DESIGN_FIELDS),
            ("softfold_prediction", "prediction.json", PREDICTION_FIELDS),
        ]
        .into_iter()
        .find(|(marker, _, _)| object.contains_key(*marker));
        let Some((_, format, fields)) = report else {
            return serde_json::from_value(value).map_err(invalid);
        };
        // A report's other fields are not read, but a misspelt one (`magnet_forse_n`) would
        // silently take the default instead: every key must be one the report has.
        if let Some(unknown) = object.keys().find(|k| !fields.contains(&k.as_str())) {
            return Err(SimError::InvalidSequence(format!(
                "unknown field `{}` in a {format} (its fields: {})",
                crate::input::quoted(unknown, crate::input::MAX_QUOTED_CHARS),
                fields.join(", ")
            )));
        }
        let part = |key: &str| object.get(key).cloned().map(|v| (key.to_string(), v));
        let keys = ["cells", "magnet_force_n", "sim", "initial_joint_angles_deg"];
        let sequence: serde_json::Map<_, _> = keys.into_iter().filter_map(part).collect();
        serde_json::from_value(serde_json::Value::Object(sequence)).map_err(invalid)
    }

    /// The same chain of cells as `model`'s: every softness, presets included, is the same cell
    /// in `model` by Table S1's correspondence, and the simulation parameters are `model`'s
    /// defaults with this sequence's protocol (`until_settled`, `max_steps`). Unchanged when
    /// it is `model`'s already. A cell given by its pressure constant is a paper cell of the
    /// softness that constant has.
    pub fn for_model(&self, model: Model) -> Result<Self, SimError> {
        let from = self.sim.model;
        if from == model {
            return Ok(self.clone());
        }
        let cells = self
            .cells
            .iter()
            .enumerate()
            .map(|(i, c)| {
                let softness = c.resolve_for(i, from)?.softness_m_per_n;
                let softness = match c.softness {
                    Some(Softness::Preset(p)) => Softness::Preset(p),
                    _ => Softness::MetresPerNewton(model.softness_from(from, softness)),
                };
                Ok(CellSpec {
                    cell_type: c.cell_type,
                    softness: Some(softness),
                    pressure_constant: None,
                })
            })
            .collect::<Result<Vec<_>, SimError>>()?;
        Ok(Self {
            cells,
            sim: SimConfig {
                until_settled: self.sim.until_settled,
                max_steps: self.sim.max_steps,
                ..SimConfig::for_model(model)
            },
            ..self.clone()
        })
    }

    /// Checks the sequence and resolves every cell.
    pub fn resolve(&self) -> Result<Vec<Cell>, SimError> {
        if self.cells.is_empty() {
            return Err(SimError::InvalidSequence(
                "the sequence has no cells".into(),
            ));
        }
        if self.cells.len() > MAX_CELLS {
            return Err(SimError::InvalidSequence(format!(
                "the sequence has {} cells, more than the {MAX_CELLS} a chain may have",
                self.cells.len()
            )));
        }
        let force = self.magnet_force_n;
        if !(force.is_finite() && (0.0..=MAX_MAGNET_FORCE_N).contains(&force)) {
            return Err(SimError::InvalidSequence(format!(
                "magnet_force_n must be a non-negative number of N, at most {MAX_MAGNET_FORCE_N}, got {force:?}"
            )));
        }
        self.sim.validate()?;
        self.cells
            .iter()
            .enumerate()
            .map(|(i, c)| c.resolve_for(i, self.sim.model))
            .collect()
    }
}

/// A `SEQ.json`'s top-level `"model"` moved into its `sim`, where the simulation parameters
/// take their defaults from it; the two must agree when both are given.
fn move_model_into_sim(value: &mut serde_json::Value) -> Result<(), SimError> {
    let Some(object) = value.as_object_mut() else {
        return Ok(());
    };
    let Some(model) = object.remove("model") else {
        return Ok(());
    };
    let sim = object
        .entry("sim")
        .or_insert_with(|| serde_json::Value::Object(Default::default()));
    let Some(sim) = sim.as_object_mut() else {
        return Ok(());
    };
    match sim.get("model") {
        Some(inner) if *inner != model => Err(SimError::InvalidSequence(format!(
            "model {model} at the top and {inner} in sim disagree"
        ))),
        _ => {
            sim.insert("model".into(), model);
            Ok(())
        }
    }
}

impl Sequence {
    /// The chain model of this sequence, with its own simulation parameters.
    pub fn model(&self) -> Result<super::ChainModel, SimError> {
        super::ChainModel::new(self.resolve()?, self.magnet_force_n, self.sim.clone())?
            .with_initial_joint_angles(&self.initial_joint_angles_deg)
    }
}
