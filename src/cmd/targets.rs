//! `softfold targets`: list the built-in targets, or load one and show what the design search
//! gets from it (centreline, chain path, cell centres), optionally as JSON and a PNG preview.
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use serde::Serialize;

use softfold::characterize::FoldModel;
use softfold::design::ceiling::{best_ceiling_per_count, layout_ceilings, LayoutCeiling};
use softfold::design::{cell_counts, plan_layouts_of, DesignConfig};
use softfold::numeric::fixed;
use softfold::render::plot::Canvas;
use softfold::shape::{
    builtin_listing, turning_angles, CentrelineGraph, ChainPath, SourceKind, Target,
};
use softfold::sim::MAX_CELLS;

use super::output::{check_destinations, json_bytes, write_all};
use crate::cmd::stdout::outln;

/// Longer side of the preview PNG, pixels.
const PREVIEW_SIDE_PX: f64 = 480.0;

/// List the built-in targets, or load a target and show its centreline, chain path and cells.
#[derive(clap::Args)]
pub struct Args {
    /// Built-in target name (see the list) or a .png, .svg or .json polyline file; omit to
    /// list the built-in targets.
    pub target: Option<String>,
    /// Resample the chain path into exactly this many cells.
    #[arg(long, conflicts_with = "pitch")]
    pub cells: Option<usize>,
    /// Resample the chain path one cell pitch apart (target units; default: the stroke width
    /// of a picture, the points as given for a polyline).
    #[arg(long)]
    pub pitch: Option<f64>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// Also write the JSON description to this file.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Draw the target region, centreline, chain path and cells to this PNG.
    #[arg(long)]
    pub png: Option<PathBuf>,
    /// Also score the design's layouts of 3 to this many cells as if folded exactly (their
    /// ceilings: the best path trim and magnet force of each count; a layout whose end comes
    /// back onto the chain has that end's cells dropped), and name the counts `softfold design`
    /// tries.
    #[arg(long, value_name = "MAX_CELLS")]
    pub ceilings: Option<usize>,
}

/// The best layout of one cell count, folded exactly.
#[derive(Serialize)]
struct CountCeiling {
    /// Magnet force of the layout, N (the fold table's packing of cells depends on it).
    magnet_force_n: f64,
    #[serde(flatten)]
    ceiling: LayoutCeiling,
    /// Within both tolerances of the default design parameters.
    meets_tolerances: bool,
}

/// What `--ceilings` adds: the ceilings by count and what `softfold design` would plan.
#[derive(Serialize)]
struct Ceilings {
    by_count: Vec<CountCeiling>,
    /// The cell counts `softfold design` tries at its defaults; absent when it refuses the
    /// target.
    design_cell_counts: Option<Vec<usize>>,
    /// Why `softfold design` refuses the target, if it does.
    design_refusal: Option<String>,
}

#[derive(Serialize)]
struct Listing {
    name: &'static str,
    description: &'static str,
}

#[derive(Serialize)]
struct Cells {
    pitch: f64,
    count: usize,
    centers: Vec<[f64; 2]>,
    turning_angles_deg: Vec<f64>,
}

#[derive(Serialize)]
struct Description<'a> {
    name: &'a str,
    kind: SourceKind,
    bbox: [[f64; 2]; 2],
    stroke_width: Option<f64>,
    centreline: &'a CentrelineGraph,
    chain_path: &'a ChainPath,
    chain_path_length: f64,
    cells: Cells,
    #[serde(skip_serializing_if = "Option::is_none")]
    layout_ceilings: Option<Ceilings>,
}

pub fn run(args: Args) -> Result<()> {
    let Some(spec) = args.target.as_deref() else {
        if args.cells.is_some()
            || args.pitch.is_some()
            || args.out.is_some()
            || args.png.is_some()
            || args.ceilings.is_some()
        {
            bail!("--cells, --pitch, --out, --png and --ceilings need a TARGET");
        }
        return list(args.json);
    };
    let target = Target::load(spec)?;
    check_destinations(
        args.out.iter().chain(&args.png).map(PathBuf::as_path),
        &[Path::new(spec)],
    )?;
    let path = target.chain_path()?;
    let cells = resample(&target, &path, &args)?;
    let layout_ceilings = args
        .ceilings
        .map(|most| ceilings(&target, most))
        .transpose()?;
    let description = Description {
        name: target.name(),
        kind: target.kind(),
        bbox: target.bbox(),
        stroke_width: target.stroke_width(),
        centreline: target.centreline_graph(),
        chain_path: &path,
        chain_path_length: path.length(),
        cells,
        layout_ceilings,
    };
    // Build every output before writing any, so an error leaves no file behind.
    let preview = args
        .png
        .as_ref()
        .map(|_| preview_png(&target, &path, &description.cells))
        .transpose()?;
    let json = args
        .out
        .as_ref()
        .map(|_| json_bytes(&description))
        .transpose()?;
    let files: Vec<(&Path, &[u8])> = [(&args.out, &json), (&args.png, &preview)]
        .into_iter()
        .filter_map(|(path, bytes)| Some((path.as_deref()?, bytes.as_deref()?)))
        .collect();
    write_all(&files)?;
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&description)?);
    } else {
        print_summary(&description);
    }
    Ok(())
}

fn list(json: bool) -> Result<()> {
    let listing: Vec<Listing> = builtin_listing()
        .into_iter()
        .map(|(name, description)| Listing { name, description })
        .collect();
    if json {
        outln!("{}", serde_json::to_string_pretty(&listing)?);
    } else {
        for l in &listing {
            outln!("{:<8} {}", l.name, l.description);
        }
    }
    Ok(())
}

fn resample(target: &Target, path: &ChainPath, args: &Args) -> Result<Cells> {
    let (centers, pitch) = match (args.cells, args.pitch.or(target.stroke_width())) {
        (Some(n), _) => target.chain_points_n(n)?,
        (None, Some(pitch)) => {
            if !(pitch > 0.0 && pitch.is_finite()) {
                bail!("--pitch must be a positive number, got {pitch:?}");
            }
            (target.chain_points_pitch(pitch)?, pitch)
        }
        (None, None) => {
            let pitch = path
                .points
                .windows(2)
                .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
                .sum::<f64>()
                / (path.points.len().max(2) - 1) as f64;
            (path.points.clone(), pitch)
        }
    };
    let turning_angles_deg = turning_angles(&centers, path.closed)
        .into_iter()
        .map(f64::to_degrees)
        .collect();
    Ok(Cells {
        pitch,
        count: centers.len(),
        centers,
        turning_angles_deg,
    })
}

/// The best layout ceiling of every cell count from 3 to `most`, as the design plans layouts at
/// its default parameters.
fn ceilings(target: &Target, most: usize) -> Result<Ceilings> {
    // At most the simulator's longest chain.
    if !(3..=MAX_CELLS).contains(&most) {
        bail!("--ceilings must be between 3 and {MAX_CELLS} cells, got {most}");
    }
    let cfg = DesignConfig::default();
    let counts: Vec<usize> = (3..=most).collect();
    let layouts = plan_layouts_of(target, &cfg, &counts)?;
    let model = FoldModel::builtin()?;
    let centreline = target.centreline_polylines();
    let all = layout_ceilings(&layouts, model, (target, &centreline), cfg.placement())?;
    let by_count = best_ceiling_per_count(&layouts, &all)
        .into_iter()
        .map(|(magnet_force_n, ceiling)| CountCeiling {
            magnet_force_n,
            meets_tolerances: cfg.within_tolerance(ceiling.hausdorff_pitch, ceiling.iou),
            ceiling,
        })
        .collect();
    let design_counts = cell_counts(target, cfg.max_cells);
    Ok(Ceilings {
        by_count,
        design_refusal: design_counts.as_ref().err().map(ToString::to_string),
        design_cell_counts: design_counts.ok(),
    })
}

fn print_ceilings(c: &Ceilings) {
    if let Some(counts) = &c.design_cell_counts {
        outln!("design tries {counts:?} cells");
    }
    if let Some(reason) = &c.design_refusal {
        outln!("design refuses: {reason}");
    }
    outln!("folded exactly (layout ceilings, best path trim and magnet force per count):");
    for count in &c.by_count {
        let l = &count.ceiling;
        let uncovered = l.deepest_uncovered.map_or(String::new(), |u| {
            format!(
                ", farthest uncovered ({}, {}) {:.2} pitch out",
                fixed(u.at_source[0], 1),
                fixed(u.at_source[1], 1),
                u.depth_pitch
            )
        });
        outln!(
            "  {:>2} cells  IoU {:.3}  Hausdorff {:.3} pitch  {}{uncovered}",
            l.cells,
            l.iou,
            l.hausdorff_pitch,
            if count.meets_tolerances {
                "meets both"
            } else {
                "misses"
            }
        );
    }
}

fn print_summary(d: &Description) {
    let g = d.centreline;
    outln!("target      {} ({:?})", d.name, d.kind);
    outln!(
        "size        {} x {}",
        fixed(d.bbox[1][0] - d.bbox[0][0], 2),
        fixed(d.bbox[1][1] - d.bbox[0][1], 2)
    );
    if let Some(w) = d.stroke_width {
        outln!("stroke      {} wide", fixed(w, 2));
    }
    outln!(
        "centreline  {} nodes, {} strokes, {} long",
        g.nodes.len(),
        g.edges.len(),
        fixed(g.total_length(), 2)
    );
    let retraced: Vec<String> = d
        .chain_path
        .retraced()
        .iter()
        .map(|r| format!("{}..{}", r.start, r.end))
        .collect();
    outln!(
        "chain path  {} points, {} long, {}, doubles back at points [{}], hairpins at {:?}",
        d.chain_path.points.len(),
        fixed(d.chain_path_length, 2),
        if d.chain_path.closed {
            "closed"
        } else {
            "open"
        },
        retraced.join(", "),
        d.chain_path.reversals
    );
    let angles: Vec<String> = d
        .cells
        .turning_angles_deg
        .iter()
        .map(|a| format!("{a:.0}"))
        .collect();
    outln!(
        "cells       {} at pitch {}",
        d.cells.count,
        fixed(d.cells.pitch, 3)
    );
    outln!("turns (deg) [{}]", angles.join(", "));
    if let Some(c) = &d.layout_ceilings {
        print_ceilings(c);
    }
}

fn preview_png(target: &Target, path: &ChainPath, cells: &Cells) -> Result<Vec<u8>> {
    let r = 0.5 * cells.pitch;
    let [[x0, y0], [x1, y1]] = target.bbox();
    let world = [[x0 - r, y0 - r], [x1 + r, y1 + r]];
    let aspect = (world[1][0] - world[0][0]) / (world[1][1] - world[0][1]);
    let (w, h) = if aspect >= 1.0 {
        (PREVIEW_SIDE_PX, PREVIEW_SIDE_PX / aspect)
    } else {
        (PREVIEW_SIDE_PX * aspect, PREVIEW_SIDE_PX)
    };
    let mut canvas = Canvas::new(
        w.ceil() as u32 + 20,
        h.ceil() as u32 + 20,
        world,
        10.0,
        true,
    )?;
    canvas.fill_loops(&target.outline(), [200, 200, 200, 255]);
    for c in &cells.centers {
        canvas.circle(*c, r, [220, 60, 40, 255], false);
    }
    for e in &target.centreline_graph().edges {
        canvas.polyline(&e.points, false, [40, 90, 220, 255], 1.5);
    }
    canvas.polyline(
        &path.separate_retraces(r).points,
        path.closed,
        [30, 160, 60, 255],
        1.0,
    );
    for c in &cells.centers {
        let (x, y) = canvas.to_px(*c);
        canvas.circle_px(x, y, 2.5, [220, 60, 40, 255], true);
    }
    canvas
        .encode_png()
        .with_context(|| format!("cannot draw {}", target.name()))
}
