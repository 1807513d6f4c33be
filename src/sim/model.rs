//! Which cells a chain is made of ([`Model`]): the paper's simulated cells or the hardware twin's
//! fabricated ones, and what a cell's softness means in each.
use serde::{Deserialize, Serialize};

use super::cell::{
    calibrated_softness_range, pressure_constant_for_softness, softness_for_pressure_constant,
    SoftnessPreset,
};
use super::hardware::{
    check_hardware_softness, hardware_softness_for_paper, paper_softness_for_hardware,
    HARDWARE_SOFTNESS_RANGE_M_PER_N,
};
use super::SimError;

/// The cell model of a chain.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Model {
    /// The paper's simulator (Supp. 1): ideal-gas cells, 96 connectors of an inverse-square law,
    /// no ground; simulation metres (cell radius 2).
    #[default]
    Paper,
    /// The twin of the fabricated cells (Supp. 2): elastic rings, 32 magnets, mass, ground
    /// friction; SI units at the hardware's scale ([`super::hardware`]).
    Hardware,
}

impl Model {
    pub const ALL: [Model; 2] = [Model::Paper, Model::Hardware];

    /// Its name on the command line and in output: "paper" or "hardware".
    pub fn name(self) -> &'static str {
        match self {
            Model::Paper => "paper",
            Model::Hardware => "hardware",
        }
    }

    pub fn is_paper(&self) -> bool {
        *self == Model::Paper
    }

    /// A preset's softness in this model, m/N: Table S1's software column for the paper's cells,
    /// its hardware column for the twin's.
    pub fn preset_softness_m_per_n(self, preset: SoftnessPreset) -> f64 {
        match self {
            Model::Paper => preset.paper_softness_m_per_n(),
            Model::Hardware => preset.hardware_softness_m_per_n(),
        }
    }

    /// The softness range a cell of this model may have, m/N (stiffest, softest).
    pub fn softness_range(self) -> (f64, f64) {
        match self {
            Model::Paper => calibrated_softness_range(),
            Model::Hardware => HARDWARE_SOFTNESS_RANGE_M_PER_N,
        }
    }

    /// The fold table's coordinate of a cell of softness `softness_m_per_n`: the pressure
    /// constant C (N) of a paper cell, the stiffness `1 / softness` (N/m) of a twin's ring. Both
    /// grow with stiffness; the table and the search interpolate in their logarithm.
    pub fn coordinate_for_softness(self, softness_m_per_n: f64) -> Result<f64, SimError> {
        match self {
            Model::Paper => pressure_constant_for_softness(softness_m_per_n),
            Model::Hardware => {
                check_hardware_softness(softness_m_per_n)?;
                Ok(1.0 / softness_m_per_n)
            }
        }
    }

    /// The softness (m/N) of a cell at fold-table coordinate `coordinate`
    /// ([`Model::coordinate_for_softness`]).
    pub fn softness_for_coordinate(self, coordinate: f64) -> f64 {
        match self {
            Model::Paper => softness_for_pressure_constant(coordinate),
            Model::Hardware => 1.0 / coordinate,
        }
    }

    /// A preset's fold-table coordinate.
    pub fn preset_coordinate(self, preset: SoftnessPreset) -> Result<f64, SimError> {
        self.coordinate_for_softness(self.preset_softness_m_per_n(preset))
    }

    /// The softness in this model of the cell that has `softness_m_per_n` in `from`: Table S1's
    /// correspondence of the paper's simulated and fabricated cells (each preset to itself,
    /// log-log in between).
    pub fn softness_from(self, from: Model, softness_m_per_n: f64) -> f64 {
        match (from, self) {
            (Model::Paper, Model::Hardware) => hardware_softness_for_paper(softness_m_per_n),
            (Model::Hardware, Model::Paper) => paper_softness_for_hardware(softness_m_per_n),
            _ => softness_m_per_n,
        }
    }
}
