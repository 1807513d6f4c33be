//! `softfold bench`: the forward simulator measured, one module per subcommand. `speed` (the
//! default) prints steps per second and how long a 16-cell chain takes to settle; `accuracy`
//! compares backends and resolutions against a fine reference (and the fold table), with a
//! Pareto plot of time against error; `convergence` refines each backend's settings on the
//! benchmark chains until the folds stop changing, and checks that the two backends agree;
//! `stability` runs hard cases on each backend; `equilibrium` folds two chains to rest at every
//! setting a design could verify with, time beside error; `corpus` designs every target of the design
//! corpus and reports the success rate; `twin` sets a fold on the hardware twin against one on
//! the paper model.
use anyhow::Result;

mod accuracy;
mod convergence;
mod corpus;
mod corpus_chains;
mod corpus_row;
mod equilibrium;
mod speed;
mod stability;
mod twin;

/// `softfold bench [speed|accuracy|convergence|stability|equilibrium|corpus|twin]`; without a subcommand, `speed` with the flags given.
#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct Args {
    #[command(subcommand)]
    command: Option<BenchCommand>,
    #[command(flatten)]
    speed: speed::SpeedArgs,
}

#[derive(clap::Subcommand)]
enum BenchCommand {
    /// Steps per second, 2 and 16 cells at N = 100 and 48, and the steps and time for 16 cells
    /// at N = 100 to settle (the default).
    Speed(speed::SpeedArgs),
    /// Time against error of both backends at several resolutions, and of the fold table.
    Accuracy(accuracy::AccuracyArgs),
    /// Each backend's folds of the benchmark chains as its substeps and solver passes are
    /// refined; where each converges, and how far the two backends' converged folds differ.
    Convergence(convergence::ConvergenceArgs),
    /// Hard cases (very stiff or soft cells, long chains, large steps) on each backend.
    Stability(stability::StabilityArgs),
    /// The 16-cell chain and 12 curling cells folded to rest at every setting a design could
    /// verify with: each setting's time beside its error against the converged reference.
    Equilibrium(equilibrium::EquilibriumArgs),
    /// Designs every target of the corpus (targets/corpus/: two faces' letters and digits,
    /// silhouettes, strokes) with the design defaults: a table of cells, errors, entropy and
    /// time, and the success rate.
    Corpus(corpus::CorpusArgs),
    /// A fold on the hardware twin against one on the paper model: three cells of three
    /// presets at 1.5 N, at one shared setting and until settled at each model's defaults.
    Twin(twin::TwinArgs),
}

pub fn run(args: Args) -> Result<()> {
    match args.command {
        None => speed::run(args.speed),
        Some(BenchCommand::Speed(a)) => speed::run(a),
        Some(BenchCommand::Accuracy(a)) => accuracy::run(a),
        Some(BenchCommand::Convergence(a)) => convergence::run(a),
        Some(BenchCommand::Stability(a)) => stability::run(a),
        Some(BenchCommand::Equilibrium(a)) => equilibrium::run(a),
        Some(BenchCommand::Corpus(a)) => corpus::run(a),
        Some(BenchCommand::Twin(a)) => twin::run(a),
    }
}

/// `x` with `precision` decimals, or "-" for none.
pub(super) fn opt(x: Option<f64>, precision: usize) -> String {
    x.map_or("-".into(), |x| format!("{x:.precision$}"))
}
