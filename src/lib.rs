//! softfold: inverse design of self-folding chains of soft robotic cells.
pub mod render;
pub mod shape;
pub mod sim;
