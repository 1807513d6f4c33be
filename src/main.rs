//! The `softfold` command line: parses arguments and dispatches to one module per subcommand.
// Standard output goes through `cmd::stdout::outln!`, which ends quietly on a closed pipe.
#![warn(clippy::print_stdout)]
use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod cmd;
#[cfg(feature = "serve")]
mod serve;

/// Inverse design of self-folding chains of soft robotic cells.
#[derive(Parser)]
#[command(name = "softfold", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Design a cell sequence that folds into a target shape (the main job; default target E).
    Design(cmd::design::Args),
    /// Fold a cell sequence (SEQ.json) from the straight chain and measure it.
    Simulate(cmd::simulate::Args),
    /// List the built-in target shapes.
    Targets(cmd::targets::Args),
    /// Curvature entropy of a folded chain or polyline; `--figure6` reproduces the paper's Fig. 6.
    Entropy(cmd::entropy::Args),
    /// Characterization sweeps of the paper (Fig. S1, Fig. 4, Fig. S3) and the fold lookup table.
    Characterize(cmd::characterize::Args),
    /// Benchmarks: the forward simulator's speed, accuracy, convergence and stability; the
    /// design corpus.
    Bench(cmd::bench::Args),
    /// Design and fold in the browser: a local web page (default http://127.0.0.1:8080/).
    #[cfg(feature = "serve")]
    Serve(cmd::serve::Args),
}

fn main() -> ExitCode {
    cmd::crash::report_panics_in_one_line();
    let cli = Cli::parse();
    let result = cmd::crash::exit_code_2_on_panic(|| match cli.command {
        Command::Design(args) => cmd::design::run(args),
        Command::Simulate(args) => cmd::simulate::run(args),
        Command::Targets(args) => cmd::targets::run(args),
        Command::Entropy(args) => cmd::entropy::run(args),
        Command::Characterize(args) => cmd::characterize::run(args),
        Command::Bench(args) => cmd::bench::run(args),
        #[cfg(feature = "serve")]
        Command::Serve(args) => cmd::serve::run(args),
    });
    cmd::stdout::flush();
    match result {
        Some(Ok(())) => ExitCode::SUCCESS,
        Some(Err(err)) => {
            // One line, naming the problem: the whole context chain joined by ": ", with what
            // it quotes of the input cut short.
            eprintln!("error: {}", softfold::input::one_line(&format!("{err:#}")));
            ExitCode::from(2)
        }
        // The panic hook has said what happened.
        None => ExitCode::from(2),
    }
}
