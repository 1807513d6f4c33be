//! `softfold simulate`: fold one cell sequence from the straight chain, measure it, draw it.
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

use super::choice::{BackendArg, ModelArg};
use super::output::{check_destinations, write_all};
use super::progress;
use softfold::design::chains::refold::ChainsToFold;
use softfold::design::refold::score_refold;
use softfold::render;
use softfold::sim::run::{planned_steps, simulate, SimOverrides, Simulated};
use softfold::sim::{ChainModel, FoldOutcome, Model, Sequence, SimError};

#[derive(clap::Args)]
pub struct Args {
    /// The cell sequence (SEQ.json, see the README), or a design.json or prediction.json, whose
    /// chains (one, or several) are folded; several are laid where the design lays them and
    /// their union scored against the whole target.
    pub(super) seq: PathBuf,
    /// Write the measurements and all parameters as JSON here.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Draw the folded chain as SVG here.
    #[arg(long)]
    svg: Option<PathBuf>,
    /// Draw the folded chain as PNG here.
    #[arg(long)]
    png: Option<PathBuf>,
    /// Write an animated GIF of the fold here.
    #[arg(long)]
    pub(super) anim: Option<PathBuf>,
    /// Fold steps before measuring (overrides the sequence's `sim.fold_steps`; not used with
    /// `--until-settled`).
    #[arg(long)]
    steps: Option<usize>,
    /// Membrane bodies per cell (overrides `sim.membrane_bodies`; a multiple of 4).
    #[arg(long)]
    membrane_bodies: Option<usize>,
    /// Substeps per step (overrides `sim.substeps`).
    #[arg(long)]
    substeps: Option<usize>,
    /// Fold until the chain has settled, however many steps that takes (at most
    /// `sim.max_steps`), instead of the paper's fixed `sim.fold_steps`.
    #[arg(long)]
    until_settled: bool,
    /// Integrator (fast: converged at the defaults; rapier, the reference, converges at 16 to
    /// 32 substeps: `--substeps`).
    #[arg(long, value_enum, default_value = "fast")]
    pub(super) backend: BackendArg,
    /// Cell model [default: the file's, "paper" unless it says "model": "hardware"]. Another
    /// model than the file's folds the same cells on it: each softness mapped by Table S1, the
    /// simulation parameters that model's defaults; a design.json's fold is then scored
    /// against its target (`design_score`).
    #[arg(long, value_enum)]
    model: Option<ModelArg>,
}

/// Folds `sequence` with a progress bar, keeping frames for the animation if one is asked for.
fn fold_with_progress(sequence: Sequence, args: &Args) -> Result<Simulated, SimError> {
    let planned = planned_steps(&sequence.model()?);
    let bar = progress::bar(
        planned as u64,
        &format!("folding ({} substeps)", sequence.sim.substeps),
    );
    let frame_every = args
        .anim
        .is_some()
        .then(|| (planned / ANIMATION_FRAMES).max(1));
    let folded = simulate(sequence, args.backend.into(), frame_every, &mut |step| {
        bar.set_position(step as u64);
        ControlFlow::Continue(())
    });
    bar.finish_and_clear();
    folded
}

/// Frames kept for the animation.
pub(super) const ANIMATION_FRAMES: usize = 48;
/// Width of the pictures, px.
const PICTURE_WIDTH_PX: u32 = 1000;

pub fn run(args: Args) -> Result<()> {
    let text = softfold::input::read_text(&args.seq)?;
    let name = || format!("{}", args.seq.display());
    let outputs = || output_paths(&args).into_iter().map(|(path, _)| path);
    if let Some(chains) = ChainsToFold::read(&text).with_context(name)? {
        anyhow::ensure!(
            args.model.is_none(),
            "--model folds a SEQ.json or a design of one chain; {} has {} chains",
            name(),
            chains.chains().len()
        );
        check_destinations(outputs(), &[&args.seq])?;
        return super::simulate_chains::run(&args, chains);
    }
    let sequence = Sequence::from_json(&text).with_context(name)?;
    let sequence = with_overrides(on_model(sequence, args.model).with_context(name)?, &args);
    check_destinations(outputs(), &[&args.seq])?;
    // Stiff cells can go unstable at the given substeps: the library repeats the fold with more.
    let folded = fold_with_progress(sequence, &args)?;
    if let Some(safe) = &folded.safe_settings {
        eprintln!(
            "warning: {}; re-run with {} substeps (recorded as safe_settings)",
            safe.reason, safe.substeps
        );
    }
    let (model, outcome) = (&folded.model, &folded.outcome);
    print_summary(model, outcome, folded.wall_s);
    let input: serde_json::Value = serde_json::from_str(&text).unwrap_or_default();
    let design_score = score_refold(&input, model, outcome)?;
    if let Some(d) = &design_score {
        eprintln!(
            "on the {} model this {} model design lands at Hausdorff {:.2} pitch, IoU {:.2} ({} both tolerances; designed: {:.2} pitch, {:.2})",
            d.model.name(),
            d.designed_model.name(),
            d.hausdorff_pitch,
            d.iou,
            if d.within_tolerance { "within" } else { "NOT within" },
            d.designed_hausdorff_pitch,
            d.designed_iou
        );
    }
    let picture = render::chain_picture(model, &outcome.final_positions);
    let bounds = picture.bounds(model.cfg.cell_radius * 0.5);
    let files = output_paths(&args)
        .into_iter()
        .map(|(path, output)| {
            let bytes = match output {
                Output::Report => folded
                    .report_json_scored(&args.seq, design_score.as_ref())?
                    .into_bytes(),
                Output::Svg => render::to_svg(&picture, bounds, PICTURE_WIDTH_PX).into_bytes(),
                Output::Png => {
                    render::encode_png(&render::rasterize(&picture, bounds, PICTURE_WIDTH_PX))?
                }
                Output::Animation => {
                    render::fold_animation(model, &folded.frames, PICTURE_WIDTH_PX / 2)?
                }
            };
            Ok((path, bytes))
        })
        .collect::<Result<Vec<_>>>()?;
    let files: Vec<(&Path, &[u8])> = files.iter().map(|(p, b)| (*p, b.as_slice())).collect();
    write_all(&files)
}

/// The files `simulate` can write.
#[derive(Clone, Copy)]
pub(super) enum Output {
    Report,
    Svg,
    Png,
    Animation,
}

/// Every output asked for, with its path.
pub(super) fn output_paths(args: &Args) -> Vec<(&Path, Output)> {
    [
        (&args.out, Output::Report),
        (&args.svg, Output::Svg),
        (&args.png, Output::Png),
        (&args.anim, Output::Animation),
    ]
    .into_iter()
    .filter_map(|(path, output)| path.as_deref().map(|p| (p, output)))
    .collect()
}

/// `sequence` as `model`'s cells, when given and another than its own ([`Sequence::for_model`]).
fn on_model(sequence: Sequence, model: Option<ModelArg>) -> Result<Sequence, SimError> {
    let Some(model) = model.map(Model::from) else {
        return Ok(sequence);
    };
    if model != sequence.sim.model {
        eprintln!(
            "note: folding the {} model's cells on the {} model (softness by Table S1, its default parameters)",
            sequence.sim.model.name(),
            model.name()
        );
    }
    sequence.for_model(model)
}

/// `sequence` with the simulation parameters `args` override.
fn with_overrides(sequence: Sequence, args: &Args) -> Sequence {
    overrides(args).apply(sequence)
}

/// The simulation parameters `args` override.
pub(super) fn overrides(args: &Args) -> SimOverrides {
    SimOverrides {
        fold_steps: args.steps,
        membrane_bodies: args.membrane_bodies,
        substeps: args.substeps,
        until_settled: args.until_settled,
    }
}

pub(super) fn print_summary(model: &ChainModel, outcome: &FoldOutcome, wall_s: f64) {
    let list = |v: &[f64], digits: usize| {
        v.iter()
            .map(|x| format!("{x:.digits$}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    let cfg = &model.cfg;
    let protocol = match (cfg.until_settled, cfg.coarse_start) {
        (true, Some(coarse)) => format!(
            "folded until settled at {} first ({} steps), then on from its rest state; at most {} steps each",
            coarse.describe(),
            outcome.coarse_start_steps,
            cfg.max_steps
        ),
        (true, None) => format!("folded until settled, at most {} steps", cfg.max_steps),
        (false, _) => "the paper's fixed protocol".to_string(),
    };
    eprintln!(
        "{} cells, {} steps ({} folding + {} measuring; {protocol}) in {wall_s:.2} s ({:.0} steps/s), {}",
        model.num_cells(),
        outcome.steps,
        outcome.steps - cfg.measure_steps,
        cfg.measure_steps,
        outcome.steps as f64 / wall_s,
        match (outcome.settled, cfg.until_settled) {
            (true, _) => "settled",
            (false, true) => "NOT settled within max_steps",
            (false, false) => "NOT settled (try --until-settled)",
        }
    );
    eprintln!(
        "contact fraction per joint: {}",
        list(&outcome.contact_fraction, 2)
    );
    eprintln!(
        "alpha per interior cell (deg): {}",
        list(&outcome.alpha_deg, 1)
    );
    let (lo, hi) = outcome
        .area_ratio
        .iter()
        .fold((f64::INFINITY, 0.0_f64), |(lo, hi), a| {
            (lo.min(*a), hi.max(*a))
        });
    eprintln!("area ratio V/V_init: {lo:.4} .. {hi:.4}");
}
