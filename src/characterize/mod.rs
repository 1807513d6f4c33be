//! Characterization of single folds (paper Fig. 4, Fig. S1, Fig. S3) and the fold lookup table
//! that the design search queries instead of simulating.
pub mod calibration;
pub mod generate;
pub mod hardware;
pub mod study;
pub mod sweep;
pub mod table;

pub use table::{
    fallback_magnet_forces_n, FoldModel, FoldTable, TableError, LOW_MAGNET_FORCE_N,
    STRONG_MAGNET_FORCE_N, TABLE_MAGNET_FORCES_N, TABLE_SPREAD_FORCES_N,
};
