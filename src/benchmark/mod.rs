//! The benchmark chains: the fixed chains that `softfold bench` folds to measure speed,
//! accuracy and convergence, and that the cross-check tests fold on both backends; and the
//! design corpus ([`corpus`]) that `softfold bench corpus` designs.
use serde::{Deserialize, Serialize};

pub mod accuracy;
pub mod convergence;
pub mod corpus;

use crate::characterize::sweep::types_for;
use crate::sim::{
    CellSpec, CellType, ChainModel, FoldDirection, SimConfig, SimError, Softness, SoftnessPreset,
    DEFAULT_MAGNET_FORCE_N,
};

/// Types of the mixed chains, cycled: folds come in runs of both directions.
pub const MIXED_TYPES: [CellType; 8] = [
    CellType::A,
    CellType::B,
    CellType::B,
    CellType::A,
    CellType::C,
    CellType::D,
    CellType::D,
    CellType::C,
];

/// A benchmark chain: its cells as a user would write them, and its magnets.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BenchChain {
    pub name: String,
    pub cells: Vec<CellSpec>,
    /// Force between two connectors in contact, N.
    pub magnet_force_n: f64,
}

impl BenchChain {
    /// The chain with simulation parameters `cfg`.
    pub fn model(&self, cfg: &SimConfig) -> Result<ChainModel, SimError> {
        let cells = self
            .cells
            .iter()
            .enumerate()
            .map(|(i, c)| c.resolve_for(i, cfg.model))
            .collect::<Result<Vec<_>, _>>()?;
        ChainModel::new(cells, self.magnet_force_n, cfg.clone())
    }

    /// Cells of the given types and softness.
    pub fn new(
        name: impl Into<String>,
        cells: impl IntoIterator<Item = (CellType, Softness)>,
        magnet_force_n: f64,
    ) -> Self {
        Self {
            name: name.into(),
            cells: cells
                .into_iter()
                .map(|(cell_type, softness)| CellSpec {
                    cell_type,
                    softness: Some(softness),
                    pressure_constant: None,
                })
                .collect(),
            magnet_force_n,
        }
    }

    /// Cells of the given softness presets, whose joints fold the given ways (types from
    /// [`types_for`]).
    pub fn folding(
        name: impl Into<String>,
        softness: &[SoftnessPreset],
        directions: &[FoldDirection],
        magnet_force_n: f64,
    ) -> Self {
        let types = types_for(directions);
        let cells = types
            .into_iter()
            .zip(softness.iter().map(|&p| Softness::Preset(p)));
        Self::new(name, cells, magnet_force_n)
    }
}

/// A mixed chain of `cells` cells: types cycling through [`MIXED_TYPES`], softness cycling the
/// presets from max_soft to max_stiff.
pub fn mixed_chain(cells: usize, magnet_force_n: f64) -> BenchChain {
    BenchChain::new(
        format!("{cells} mixed cells"),
        (0..cells).map(|i| {
            (
                MIXED_TYPES[i % MIXED_TYPES.len()],
                Softness::Preset(SoftnessPreset::ALL[i % SoftnessPreset::ALL.len()]),
            )
        }),
        magnet_force_n,
    )
}

/// The mixed chains of `bench accuracy`, 3, 6 and 12 cells long (the longest as long as a
/// letter's chain, with runs of folds both ways as in a letter), at `magnet_force_n`.
pub fn accuracy_chains(magnet_force_n: f64) -> Vec<BenchChain> {
    use FoldDirection::{Down, Up};
    use SoftnessPreset::{MaxSoft, MaxStiff, Mid, Soft, Stiff};
    vec![
        BenchChain::folding(
            "3 cells",
            &[MaxSoft, Mid, MaxStiff],
            &[Up, Up],
            magnet_force_n,
        ),
        BenchChain::folding(
            "6 cells",
            &[Soft, MaxStiff, MaxSoft, Stiff, Mid, Soft],
            &[Up, Down, Down, Up, Up],
            magnet_force_n,
        ),
        BenchChain::folding(
            "12 cells",
            &[
                MaxSoft, Mid, MaxSoft, Soft, MaxStiff, Stiff, MaxSoft, MaxSoft, Mid, Soft,
                MaxStiff, Soft,
            ],
            &[Up, Up, Down, Up, Down, Down, Up, Up, Up, Down, Down],
            magnet_force_n,
        ),
    ]
}

/// A 12-cell chain designed for a V-like glyph, on which the two backends once disagreed by 20
/// to 25 deg at single cells (rapier's recycled contacts held it half folded, docs/model.md).
pub fn v_chain() -> BenchChain {
    use CellType::{A, B};
    let cells = [
        (A, 0.0733),
        (A, 0.0789),
        (B, 0.1673),
        (A, 0.1516),
        (B, 0.1553),
        (A, 0.6328),
        (A, 0.6328),
        (A, 0.6328),
        (B, 0.2599),
        (A, 0.6328),
        (B, 0.3544),
        (A, 0.4111),
    ];
    BenchChain::new(
        "V chain",
        cells
            .into_iter()
            .map(|(t, s)| (t, Softness::MetresPerNewton(s))),
        2.5,
    )
}

/// The chains of `bench convergence` and of the backend cross-check: a soft and a stiff pair,
/// the chains of `bench accuracy`, the V chain, 16 mixed cells, and 12 of the softest cells all
/// folding one way, which curl onto themselves.
pub fn convergence_chains() -> Vec<BenchChain> {
    let force = DEFAULT_MAGNET_FORCE_N;
    let pair = |name: &str, p: SoftnessPreset| {
        BenchChain::new(
            name,
            [CellType::A, CellType::B].map(|t| (t, Softness::Preset(p))),
            force,
        )
    };
    let mut chains = vec![
        pair("max_soft pair", SoftnessPreset::MaxSoft),
        pair("max_stiff pair", SoftnessPreset::MaxStiff),
    ];
    chains.extend(accuracy_chains(force));
    chains.push(v_chain());
    chains.push(mixed_chain(16, force));
    chains.push(self_folding_chain());
    chains
}

/// 12 of the softest cells all folding one way, which curl onto themselves.
pub fn self_folding_chain() -> BenchChain {
    BenchChain::new(
        "12 x max_soft, folding onto itself",
        [(CellType::A, Softness::Preset(SoftnessPreset::MaxSoft)); 12],
        DEFAULT_MAGNET_FORCE_N,
    )
}
