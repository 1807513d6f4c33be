//! `softfold simulate design.json` of a design of several chains: every chain folded from
//! straight in turn, each measured; the pictures show them where the assembly lays them (side by
//! side, for a prediction, which has no poses).
use std::ops::ControlFlow;
use std::path::Path;

use anyhow::Result;

use super::output::write_all;
use super::progress;
use super::simulate::{output_paths, overrides, print_summary, Args, Output, ANIMATION_FRAMES};
use softfold::design::chains::read::ChainSequence;
use softfold::design::chains::refold::{ChainsToFold, FoldSettings, FoldedAssembly};
use softfold::design::chains::score::AssemblyScore;
use softfold::render::{self, Picture, CHAIN_COLOURS};
use softfold::shape::RigidMotion;
use softfold::sim::run::Simulated;
use softfold::sim::Vec2;

/// Width of the pictures, px.
const PICTURE_WIDTH_PX: u32 = 1000;

/// Folds every chain of `chains` (read from `args.seq`) at once and writes what `args` asks for.
pub fn run(args: &Args, chains: ChainsToFold) -> Result<()> {
    let settings = FoldSettings {
        overrides: overrides(args),
        backend: args.backend.into(),
        frames: args.anim.is_some().then_some(ANIMATION_FRAMES),
    };
    let count = chains.chains().len();
    let bar = progress::bar(
        chains.planned_steps(&settings.overrides)? as u64,
        &format!("folding {count} chains"),
    );
    let assembly = chains.fold(&settings, &|done| {
        bar.set_position(done as u64);
        ControlFlow::Continue(())
    });
    bar.finish_and_clear();
    let assembly = assembly?;
    print_chains(&assembly);
    let (chains, folded) = (&assembly.chains, &assembly.folded);
    let places = places(&assembly);
    let last: Vec<&[Vec2]> = folded
        .iter()
        .map(|f| f.outcome.final_positions.as_slice())
        .collect();
    let picture = assembly_picture(folded, &last, &places);
    let bounds =
        picture.bounds(0.5 * chains[0].scale_target_per_m * folded[0].model.cfg.cell_radius);
    let files = output_paths(args)
        .into_iter()
        .map(|(path, output)| {
            let bytes = match output {
                Output::Report => assembly.report_json(&args.seq)?.into_bytes(),
                Output::Svg => render::to_svg(&picture, bounds, PICTURE_WIDTH_PX).into_bytes(),
                Output::Png => {
                    render::encode_png(&render::rasterize(&picture, bounds, PICTURE_WIDTH_PX))?
                }
                Output::Animation => animation(folded, &places)?,
            };
            Ok((path, bytes))
        })
        .collect::<Result<Vec<_>>>()?;
    let files: Vec<(&Path, &[u8])> = files.iter().map(|(p, b)| (*p, b.as_slice())).collect();
    write_all(&files)
}

/// Every chain's fold on stderr, then the assembly's score.
fn print_chains(assembly: &FoldedAssembly) {
    for (k, (chain, fold)) in assembly.chains.iter().zip(&assembly.folded).enumerate() {
        if let Some(safe) = &fold.safe_settings {
            eprintln!(
                "warning: chain {}: {}; re-run with {} substeps (recorded as safe_settings)",
                k + 1,
                safe.reason,
                safe.substeps
            );
        }
        eprintln!("chain {} ({}):", k + 1, chain.piece);
        print_summary(&fold.model, &fold.outcome, fold.wall_s);
    }
    match &assembly.laid {
        Ok(laid) => eprintln!("{}", describe(&laid.score)),
        Err(why) => eprintln!("note: the assembly is not scored: {why}"),
    }
}

/// The assembly's score in words.
fn describe(score: &AssemblyScore) -> String {
    format!(
        "assembly ({} cells, every chain laid where the design lays it): Hausdorff {:.2} pitch, IoU {:.2} ({} both tolerances)",
        score.cells,
        score.hausdorff_pitch,
        score.iou,
        if score.within_tolerances { "within" } else { "NOT within" }
    )
}

/// Where each chain is drawn: where the assembly lays it at its scale, or, when it cannot be
/// laid, every chain side by side, a cell's width apart.
fn places(assembly: &FoldedAssembly) -> Vec<(RigidMotion, f64)> {
    if let Ok(laid) = &assembly.laid {
        return laid
            .chains
            .iter()
            .zip(&assembly.chains)
            .map(|(l, c)| (l.motion, c.scale_target_per_m))
            .collect();
    }
    side_by_side(&assembly.chains, &assembly.folded)
}

/// Every chain at its pose, or, when a chain has none, side by side, a cell's width apart.
fn side_by_side(chains: &[ChainSequence], folded: &[Simulated]) -> Vec<(RigidMotion, f64)> {
    if chains.iter().all(|c| c.pose.is_some()) {
        return chains
            .iter()
            .map(|c| {
                (
                    c.pose.expect("every chain has a pose"),
                    c.scale_target_per_m,
                )
            })
            .collect();
    }
    let mut x = 0.0;
    folded
        .iter()
        .map(|f| {
            let centres = &f.outcome.centers;
            let (lo, hi) = centres
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), c| {
                    (lo.min(c[0]), hi.max(c[0]))
                });
            let r = f.model.cfg.cell_outer_radius();
            let motion = RigidMotion {
                angle: 0.0,
                from: [lo - r, 0.0],
                to: [x, 0.0],
            };
            x += hi - lo + 4.0 * r;
            (motion, 1.0)
        })
        .collect()
}

/// The chains at `positions`, each moved to its place and filled with its colour.
fn assembly_picture(
    folded: &[Simulated],
    positions: &[&[Vec2]],
    places: &[(RigidMotion, f64)],
) -> Picture {
    let mut picture = Picture::default();
    for (k, ((f, positions), (motion, scale))) in
        folded.iter().zip(positions).zip(places).enumerate()
    {
        let to_world = |p: [f64; 2]| motion.apply([p[0] * scale, p[1] * scale]);
        let fill = CHAIN_COLOURS[k % CHAIN_COLOURS.len()];
        render::add_chain_filled(&mut picture, &f.model, positions, (&to_world, *scale), fill);
    }
    picture
}

/// Every chain folding at once in its place; a chain that settled early held at rest.
fn animation(folded: &[Simulated], places: &[(RigidMotion, f64)]) -> Result<Vec<u8>> {
    let length = folded.iter().map(|f| f.frames.len()).max().unwrap_or(0);
    let pictures: Vec<Picture> = (0..length)
        .map(|i| {
            let positions: Vec<&[Vec2]> = folded
                .iter()
                .map(|f| {
                    f.frames
                        .get(i)
                        .or(f.frames.last())
                        .map_or(&[][..], Vec::as_slice)
                })
                .collect();
            assembly_picture(folded, &positions, places)
        })
        .collect();
    let margin = places[0].1 * folded[0].model.cfg.cell_radius;
    Ok(render::animate(&pictures, margin, PICTURE_WIDTH_PX / 2)?)
}
