//! Fabrication output: per cell the magnet pattern and the hardware softness preset, with the PDMS
//! ring that gives it (paper Supp. 2.1, Eq. 6-8; the ring by [`pdms_ring_for_softness`]).
//!
//! A paper-model design's cell is built as the hardware preset nearest (in log softness) to its
//! simulated softness, Table S1's hardware column; a hardware-twin design's cell as its own
//! softness, which the twin has simulated, with the nearest preset named beside it. The ring
//! alone sets the cell's hardware softness.
use serde::Serialize;

pub use crate::sim::hardware::{pdms_ring_for_softness, Ring};
use crate::sim::{CellType, Model, QuadrantPoles, SoftnessPreset};

/// What to build for one cell.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CellFabrication {
    #[serde(rename = "type")]
    pub cell_type: CellType,
    pub poles: QuadrantPoles,
    /// The hardware preset nearest (in log softness) to the designed softness.
    pub preset: SoftnessPreset,
    /// The softness to build, m/N: the preset's for a paper-model design, the cell's own for a
    /// hardware-twin design.
    pub hardware_softness_m_per_n: f64,
    pub ring: Ring,
}

/// The preset nearest to `softness_m_per_n` (the paper model's) in log softness.
pub fn nearest_preset(softness_m_per_n: f64) -> SoftnessPreset {
    nearest_preset_in(Model::Paper, softness_m_per_n)
}

/// The preset of `model` nearest to `softness_m_per_n` in log softness.
pub fn nearest_preset_in(model: Model, softness_m_per_n: f64) -> SoftnessPreset {
    let x = softness_m_per_n.ln();
    let distance = |p: &SoftnessPreset| (model.preset_softness_m_per_n(*p).ln() - x).abs();
    SoftnessPreset::ALL
        .into_iter()
        .min_by(|a, b| distance(a).total_cmp(&distance(b)))
        .expect("five presets")
}

/// How to build a cell of type `cell_type` and softness `softness_m_per_n` of `model`.
pub fn fabricate(cell_type: CellType, softness_m_per_n: f64, model: Model) -> CellFabrication {
    let preset = nearest_preset_in(model, softness_m_per_n);
    let hw = match model {
        Model::Paper => preset.hardware_softness_m_per_n(),
        Model::Hardware => softness_m_per_n,
    };
    CellFabrication {
        cell_type,
        poles: cell_type.quadrants(),
        preset,
        hardware_softness_m_per_n: hw,
        ring: pdms_ring_for_softness(hw),
    }
}
