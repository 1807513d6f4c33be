//! Every integration test, one module per capability (the files beside this one), built as
//! one test binary: a binary per file, each linked against the library, cost CI minutes, and
//! one process runs the tests of every capability side by side on every core.
//! Run one capability with `cargo test --test suite sim_settle::`.

mod common;

mod backend_crosscheck;
mod calibration;
mod cli_bench;
mod cli_simulate;
mod cli_stdout;
mod corpus;
mod design_chains;
mod design_determinism;
mod design_errors;
mod design_layout_ceiling;
mod design_prediction;
mod design_progress;
mod design_robustness;
mod design_screening;
mod design_targets;
mod docs_defaults;
mod entropy_curvature;
mod entropy_figure6;
mod fold_model;
mod fuzz_loaders;
mod input_diagnoses;
mod input_limits;
mod output_no_partial;
#[cfg(feature = "serve")]
mod serve_api;
#[cfg(feature = "serve")]
mod serve_guard;
mod shape_chains;
mod shape_errors;
mod shape_metrics;
mod shape_resample;
mod shape_targets;
mod sim_coarse_start;
mod sim_deflection;
mod sim_determinism;
mod sim_hardware_twin;
mod sim_initial_bend;
mod sim_long_chain;
mod sim_pair_fold;
mod sim_settle;
mod sim_single_cell;
mod sim_triple_alpha;
mod sim_type_table;
mod stability;
