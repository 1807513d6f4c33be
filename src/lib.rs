//! softfold: inverse design of self-folding chains of soft robotic cells.
pub mod benchmark;
pub mod characterize;
pub mod design;
pub mod input;
pub mod numeric;
pub mod output;
pub mod render;
pub mod shape;
pub mod sim;
