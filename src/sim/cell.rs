//! Cells: magnet types (Griffith-style quadrant patterns), fold directions and softness.
use serde::{Deserialize, Serialize};

use super::SimError;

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

    /// Pressure constant C (N per body at the reference resolution) of this preset.
    pub fn pressure_constant(self) -> Result<f64, SimError> {
        pressure_constant_for_softness(self.paper_softness_m_per_n())
    }
}

/// Pressure constant C (N) of a cell of the given softness (m/N), interpolated (log-log, linear)
/// in the deflection calibration. Softness outside the calibrated range is an error.
pub fn pressure_constant_for_softness(softness_m_per_n: f64) -> Result<f64, SimError> {
    let points = &CALIBRATION;
    let (s_lo, s_hi) = calibrated_softness_range();
    if !(softness_m_per_n >= s_lo && softness_m_per_n <= s_hi) {
        return Err(SimError::InvalidSequence(format!(
            "softness {softness_m_per_n} m/N is outside the calibrated range [{s_lo:.3e}, {s_hi:.3e}] m/N"
        )));
    }
    let x = softness_m_per_n.ln();
    let k = points
        .windows(2)
        .position(|w| x <= w[0].1.ln() && x >= w[1].1.ln())
        .unwrap_or(points.len() - 2);
    let ((c0, s0), (c1, s1)) = (points[k], points[k + 1]);
    let t = (x - s0.ln()) / (s1.ln() - s0.ln());
    Ok((c0.ln() + t * (c1.ln() - c0.ln())).exp())
}

/// The softness range the calibration covers, m/N (stiffest, softest).
pub fn calibrated_softness_range() -> (f64, f64) {
    (CALIBRATION[CALIBRATION.len() - 1].1, CALIBRATION[0].1)
}

/// Softness (m/N) of a cell with pressure constant `c` (N), interpolated log-log in the
/// calibration; extrapolated from its end segments for C outside it.
pub fn softness_for_pressure_constant(c: f64) -> f64 {
    let points = &CALIBRATION;
    let x = c.ln();
    let k = points
        .windows(2)
        .position(|w| x <= w[1].0.ln())
        .unwrap_or(points.len() - 2);
    let ((c0, s0), (c1, s1)) = (points[k], points[k + 1]);
    let t = (x - c0.ln()) / (c1.ln() - c0.ln());
    (s0.ln() + t * (s1.ln() - s0.ln())).exp()
}

/// The softness calibration: (pressure constant C in N, softness in m/N measured by the
/// force-deflection test, `softfold characterize deflection`), C increasing.
const CALIBRATION: [(f64, f64); 12] = [
    (10.0, 0.63285),
    (17.2405, 0.36726),
    (29.7236, 0.21266),
    (51.2451, 0.12344),
    (88.3494, 0.071639),
    (152.3192, 0.04158),
    (262.6065, 0.024195),
    (452.7478, 0.014054),
    (780.5618, 0.0081707),
    (1345.7307, 0.004762),
    (2320.1127, 0.0027884),
    (4000.0, 0.0016402),
];
