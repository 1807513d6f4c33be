//! Cells: magnet types (Griffith-style quadrant patterns), fold directions and softness.
use serde::{Deserialize, Serialize};

use super::SimError;
use crate::numeric::{log_log_extrapolate, log_log_interpolate};

/// A magnetic pole of a connector section.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Pole {
    N,
    S,
}

impl Pole {
    /// Magnetic pole strength sign: opposite signs attract.
    pub fn charge(self) -> f64 {
        match self {
            Pole::N => 1.0,
            Pole::S => -1.0,
        }
    }
}

/// The four quadrant sections of a cell, named with the chain running along +x:
/// "front" faces the next cell (+x), "upper" is +y.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct QuadrantPoles {
    pub upper_front: Pole,
    pub upper_back: Pole,
    pub lower_back: Pole,
    pub lower_front: Pole,
}

/// One of the four cell types. The front pair is NN (A, B) or SS (C, D); the back pair, upper then
/// lower, is NS (A, C) or SN (B, D). At every joint exactly one side faces opposite poles.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum CellType {
    A,
    B,
    C,
    D,
}

/// Which way a joint folds, seen along the chain: `Up` turns the chain left (counter-clockwise,
/// positive turning angle), `Down` turns it right.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FoldDirection {
    Up,
    Down,
}

impl FoldDirection {
    /// +1 for a left (counter-clockwise) fold, -1 for a right fold.
    pub fn sign(self) -> f64 {
        match self {
            FoldDirection::Up => 1.0,
            FoldDirection::Down => -1.0,
        }
    }
}

impl CellType {
    pub const ALL: [CellType; 4] = [CellType::A, CellType::B, CellType::C, CellType::D];

    pub fn quadrants(self) -> QuadrantPoles {
        use Pole::{N, S};
        let (front, upper_back, lower_back) = match self {
            CellType::A => (N, N, S),
            CellType::B => (N, S, N),
            CellType::C => (S, N, S),
            CellType::D => (S, S, N),
        };
        QuadrantPoles {
            upper_front: front,
            lower_front: front,
            upper_back,
            lower_back,
        }
    }

    /// The fold at the joint between `self` (behind) and `next` (in front): towards the side where
    /// `self`'s front section and `next`'s back section have opposite poles.
    pub fn fold_towards(self, next: CellType) -> FoldDirection {
        if self.quadrants().upper_front != next.quadrants().upper_back {
            FoldDirection::Up
        } else {
            FoldDirection::Down
        }
    }

    /// A type for the cell after `self` that makes their joint fold `direction`, choosing among
    /// the two that do by `front`, the pole of the new cell's own front pair.
    pub fn next_for(self, direction: FoldDirection, front: Pole) -> CellType {
        CellType::ALL
            .into_iter()
            .find(|t| self.fold_towards(*t) == direction && t.quadrants().upper_front == front)
            .expect("every (direction, front pole) pair has exactly one type")
    }
}

/// The paper's five softness settings (Table S1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SoftnessPreset {
    MaxSoft,
    Soft,
    Mid,
    Stiff,
    MaxStiff,
}

impl SoftnessPreset {
    pub const ALL: [SoftnessPreset; 5] = [
        SoftnessPreset::MaxSoft,
        SoftnessPreset::Soft,
        SoftnessPreset::Mid,
        SoftnessPreset::Stiff,
        SoftnessPreset::MaxStiff,
    ];

    pub fn name(self) -> &'static str {
        match self {
            SoftnessPreset::MaxSoft => "max_soft",
            SoftnessPreset::Soft => "soft",
            SoftnessPreset::Mid => "mid",
            SoftnessPreset::Stiff => "stiff",
            SoftnessPreset::MaxStiff => "max_stiff",
        }
    }

    /// The paper's software softness (Table S1), m/N.
    pub fn paper_softness_m_per_n(self) -> f64 {
        match self {
            SoftnessPreset::MaxSoft => 1.6e-1,
            SoftnessPreset::Soft => 5.9e-2,
            SoftnessPreset::Mid => 2.2e-2,
            SoftnessPreset::Stiff => 7.8e-3,
            SoftnessPreset::MaxStiff => 2.8e-3,
        }
    }

    /// The fabricated cells' softness (Table S1's hardware column), m/N.
    pub fn hardware_softness_m_per_n(self) -> f64 {
        match self {
            SoftnessPreset::MaxSoft => 8.3e-2,
            SoftnessPreset::Soft => 2.8e-2,
            SoftnessPreset::Mid => 1.2e-2,
            SoftnessPreset::Stiff => 5.9e-3,
            SoftnessPreset::MaxStiff => 2.5e-3,
        }
    }

    /// Pressure constant C (N per body at the reference resolution) of this preset.
    pub fn pressure_constant(self) -> Result<f64, SimError> {
        pressure_constant_for_softness(self.paper_softness_m_per_n())
    }
}

/// Pressure constant C (N) of a cell of the given softness (m/N), interpolated (log-log, linear)
/// in the deflection calibration. Softness outside the calibrated range is an error.
pub fn pressure_constant_for_softness(softness_m_per_n: f64) -> Result<f64, SimError> {
    let (s_lo, s_hi) = calibrated_softness_range();
    let outside = || {
        SimError::InvalidSequence(format!(
            "softness {softness_m_per_n:?} m/N is outside the calibrated range [{s_lo}, {s_hi}] m/N"
        ))
    };
    if !(softness_m_per_n >= s_lo && softness_m_per_n <= s_hi) {
        return Err(outside());
    }
    log_log_interpolate(&CALIBRATION, |&(c, s)| (s, c), softness_m_per_n).ok_or_else(outside)
}

/// The softness range the calibration covers, m/N (stiffest, softest); both ends are accepted.
/// Messages print the bounds in full (shortest round-trip form), so that a printed bound is
/// an accepted value.
pub fn calibrated_softness_range() -> (f64, f64) {
    (CALIBRATION[CALIBRATION.len() - 1].1, CALIBRATION[0].1)
}

/// The pressure constants the calibration covers, N (softest, stiffest).
pub fn calibrated_pressure_constant_range() -> (f64, f64) {
    (CALIBRATION[0].0, CALIBRATION[CALIBRATION.len() - 1].0)
}

/// Softness (m/N) of a cell with pressure constant `c` (N), interpolated log-log in the
/// calibration; extrapolated from its end segments for C outside it.
pub fn softness_for_pressure_constant(c: f64) -> f64 {
    log_log_extrapolate(&CALIBRATION, |&point| point, c)
}

/// The softness calibration: (pressure constant C in N, softness in m/N measured by the
/// force-deflection test, `softfold characterize deflection`), C increasing.
const CALIBRATION: [(f64, f64); 16] = [
    (2.0000, 7.94066e-01),
    (3.3695, 4.71469e-01),
    (5.6766, 2.79897e-01),
    (9.5635, 1.66162e-01),
    (16.1119, 9.86345e-02),
    (27.1442, 5.85516e-02),
    (45.7305, 3.47578e-02),
    (77.0434, 2.06342e-02),
    (129.7970, 1.22427e-02),
    (218.6724, 7.27042e-03),
    (368.4031, 5.53495e-03),
    (620.6584, 4.67380e-03),
    (1045.6396, 3.94844e-03),
    (1761.6164, 3.34001e-03),
    (2967.8413, 2.82468e-03),
    (5000.0000, 2.39920e-03),
];
