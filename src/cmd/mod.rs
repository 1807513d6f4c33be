//! One module per subcommand; each exposes `Args` (clap) and `run(Args) -> anyhow::Result<()>`.
pub mod bench;
pub mod chains;
pub mod characterize;
pub mod choice;
pub mod crash;
pub mod design;
pub mod entropy;
pub mod output;
pub mod prediction;
pub mod progress;
#[cfg(feature = "serve")]
pub mod serve;
pub mod simulate;
pub mod simulate_chains;
pub mod stdout;
pub mod targets;
pub mod workers;
