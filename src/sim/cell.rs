//! Cells: magnet types (Griffith-style quadrant patterns), fold directions and softness.
use serde::{Deserialize, Serialize};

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
        QuadrantPoles { upper_front: front, lower_front: front, upper_back, lower_back }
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
    pub fn pressure_constant(self) -> f64 {
        pressure_constant_for_softness(self.paper_softness_m_per_n())
    }
}

/// Placeholder mapping softness (m/N) -> pressure constant C (N), until the deflection sweep
/// calibrates it: a cell pressed flat between two plates keeps its perimeter, so its area drops
/// as `pi*d^2/4` with deflection d and the plate force grows as `6.25 * C * d^3 / R^3`; the
/// secant softness at d = R/4 (R = 2 m) is then `5.12 / C`.
pub fn pressure_constant_for_softness(softness_m_per_n: f64) -> f64 {
    PLACEHOLDER_SOFTNESS_TIMES_C / softness_m_per_n
}

/// Softness (m/N) of a cell with pressure constant `c` (N), inverse of
/// [`pressure_constant_for_softness`].
pub fn softness_for_pressure_constant(c: f64) -> f64 {
    PLACEHOLDER_SOFTNESS_TIMES_C / c
}

const PLACEHOLDER_SOFTNESS_TIMES_C: f64 = 5.12;
