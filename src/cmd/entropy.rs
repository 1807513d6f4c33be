//! `softfold entropy`: curvature entropy of a folded chain (paper Supp. 3), and `--figure6`,
//! the theoretical maximum complexity against the number of parts (paper Fig. 6).
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use serde::Serialize;
use serde_json::Value;

use softfold::render::figure::Plot;
use softfold::shape::{
    curvature_entropy, max_entropy_curves, turning_angles, ComplexityPoint, Entropy, PolylineFile,
    MIN_BIN_WIDTH_DEG,
};

use super::output::{check_figure, write_figure};
use crate::cmd::stdout::outln;

/// Bin widths, degrees, at which the entropy is always also reported, to show its dependence.
const COMPARED_BIN_WIDTHS_DEG: [f64; 3] = [2.0, 5.0, 10.0];
/// Longest chain `--figure6` computes (the uniform curve's exact search grows as n^3).
const MAX_FIGURE_PARTS: usize = 64;
const RED: [u8; 3] = [205, 40, 40];
const BLUE: [u8; 3] = [40, 80, 210];
const STAR: [u8; 3] = [240, 170, 0];

/// Curvature entropy of cell centres, or `--figure6` for the paper's Fig. 6.
#[derive(clap::Args)]
pub struct Args {
    /// Simulation result (`centers`), design (`verification.centers_target`) or JSON polyline
    /// (`points`, taken as cell centres as given).
    #[arg(required_unless_present = "figure6", conflicts_with = "figure6")]
    pub file: Option<PathBuf>,
    /// Width of the turning-angle bins, degrees; bins are centred on multiples of it.
    #[arg(long, default_value_t = 5.0)]
    pub bins_deg: f64,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// Reproduce Fig. 6: maximum complexity vs number of parts, non-uniform and uniform softness.
    #[arg(long)]
    pub figure6: bool,
    /// Largest number of parts in the figure.
    #[arg(long, default_value_t = 16)]
    pub max_parts: usize,
    /// Draw the figure to this PNG.
    #[arg(long, requires = "figure6")]
    pub png: Option<PathBuf>,
    /// Add a star for this design (or simulation result, or polyline); repeatable.
    #[arg(long = "design", requires = "figure6")]
    pub designs: Vec<PathBuf>,
}

/// Cell centres read from an entropy input file.
struct Centres {
    source: &'static str,
    points: Vec<[f64; 2]>,
    closed: bool,
}

#[derive(Serialize)]
struct BinWidthRow {
    bin_width_deg: f64,
    entropy_bits: f64,
}

#[derive(Serialize)]
struct Bin {
    centre_deg: f64,
    count: usize,
}

#[derive(Serialize)]
struct Report {
    file: String,
    source: &'static str,
    cells: usize,
    closed: bool,
    bin_width_deg: f64,
    entropy_bits: f64,
    entropy_nats: f64,
    turning_angles_deg: Vec<f64>,
    bins: Vec<Bin>,
    by_bin_width: Vec<BinWidthRow>,
}

#[derive(Serialize)]
struct Star {
    file: String,
    parts: usize,
    entropy_bits: f64,
}

#[derive(Serialize)]
struct Figure6 {
    bin_width_deg: f64,
    curves: Vec<ComplexityPoint>,
    stars: Vec<Star>,
}

pub fn run(args: Args) -> Result<()> {
    if !(args.bins_deg >= MIN_BIN_WIDTH_DEG && args.bins_deg <= 360.0) {
        bail!(
            "--bins-deg must be in [{MIN_BIN_WIDTH_DEG:e}, 360], got {:?}",
            args.bins_deg
        );
    }
    if args.figure6 {
        return figure6(&args);
    }
    let file = args
        .file
        .as_deref()
        .expect("clap requires FILE without --figure6");
    let centres = read_centres(file)?;
    let angles = turning_angles(&centres.points, centres.closed);
    let h = entropy_deg(&angles, args.bins_deg);
    let report = Report {
        file: file.display().to_string(),
        source: centres.source,
        cells: centres.points.len(),
        closed: centres.closed,
        bin_width_deg: args.bins_deg,
        entropy_bits: h.bits,
        entropy_nats: h.nats,
        turning_angles_deg: angles.iter().map(|a| a.to_degrees()).collect(),
        bins: h
            .bins
            .iter()
            .map(|&(k, count)| Bin {
                centre_deg: k as f64 * args.bins_deg,
                count,
            })
            .collect(),
        by_bin_width: COMPARED_BIN_WIDTHS_DEG
            .iter()
            .map(|&w| BinWidthRow {
                bin_width_deg: w,
                entropy_bits: entropy_deg(&angles, w).bits,
            })
            .collect(),
    };
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_report(&report, h.samples);
    }
    Ok(())
}

fn entropy_deg(angles: &[f64], bin_deg: f64) -> Entropy {
    curvature_entropy(angles, bin_deg.to_radians())
}

fn print_report(r: &Report, samples: usize) {
    outln!(
        "{}: {} with {} cell centres{}, {samples} turning angles",
        r.file,
        r.source,
        r.cells,
        if r.closed { " (closed)" } else { "" }
    );
    outln!(
        "bins       {} deg wide, centred on multiples of {} deg (0 deg is mid-bin)",
        r.bin_width_deg,
        r.bin_width_deg
    );
    outln!(
        "entropy    {:.4} bits ({:.4} nats)",
        r.entropy_bits,
        r.entropy_nats
    );
    let rows: Vec<String> = r
        .by_bin_width
        .iter()
        .map(|b| format!("{} deg: {:.4} bits", b.bin_width_deg, b.entropy_bits))
        .collect();
    outln!("by width   {}", rows.join(", "));
    let angles: Vec<String> = r
        .turning_angles_deg
        .iter()
        .map(|a| format!("{a:.1}"))
        .collect();
    outln!("turns deg  [{}]", angles.join(", "));
}

/// Reads cell centres from a simulation result, a design or a polyline, told apart by their
/// fields.
fn read_centres(path: &Path) -> Result<Centres> {
    let name = path.display();
    let text = softfold::input::read_text(path)?;
    let value: Value = softfold::input::check_unique_keys(&text)
        .and_then(|()| serde_json::from_str(&text))
        .with_context(|| format!("{name}: not JSON"))?;
    let points_of = |v: &Value, field: &str| -> Result<Vec<[f64; 2]>> {
        serde_json::from_value(v.clone())
            .with_context(|| format!("{name}: `{field}` is not a list of [x, y] points"))
    };
    let centres = if value.get("points").is_some() {
        let file: PolylineFile = serde_json::from_value(value)
            .with_context(|| format!("{name}: not a valid JSON polyline"))?;
        Centres {
            source: "polyline",
            points: file.points,
            closed: file.closed,
        }
    } else if let Some(c) = value.get("centers") {
        Centres {
            source: "simulation result",
            points: points_of(c, "centers")?,
            closed: false,
        }
    } else if let Some(c) = value
        .get("verification")
        .and_then(|v| v.get("centers_target"))
    {
        Centres {
            source: "design",
            points: points_of(c, "verification.centers_target")?,
            closed: false,
        }
    } else {
        bail!("{name}: not a simulation result, design or polyline (no `centers`, `verification.centers_target` or `points`)");
    };
    if centres.points.iter().flatten().any(|v| !v.is_finite()) {
        bail!("{name}: coordinates must be finite numbers");
    }
    Ok(centres)
}

fn figure6(args: &Args) -> Result<()> {
    if !(1..=MAX_FIGURE_PARTS).contains(&args.max_parts) {
        bail!(
            "--max-parts must be between 1 and {MAX_FIGURE_PARTS}, got {}",
            args.max_parts
        );
    }
    if let Some(png) = &args.png {
        check_figure(png)?;
    }
    let curves = max_entropy_curves(args.max_parts);
    let stars = args
        .designs
        .iter()
        .map(|path| {
            let c = read_centres(path)?;
            let h = entropy_deg(&turning_angles(&c.points, c.closed), args.bins_deg);
            Ok(Star {
                file: path.display().to_string(),
                parts: c.points.len(),
                entropy_bits: h.bits,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let figure = Figure6 {
        bin_width_deg: args.bins_deg,
        curves,
        stars,
    };
    if let Some(png) = &args.png {
        write_figure(png, &draw_figure6(&figure))?;
    }
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&figure)?);
    } else {
        outln!("parts  non-uniform bits  uniform bits  uniform distinct angles");
        for p in &figure.curves {
            outln!(
                "{:>5}  {:>16.4}  {:>12.4}  {:>23}",
                p.parts,
                p.non_uniform_bits,
                p.uniform_bits,
                p.uniform_distinct
            );
        }
        for s in &figure.stars {
            outln!(
                "star   {} : {} parts, {:.4} bits",
                s.file,
                s.parts,
                s.entropy_bits
            );
        }
    }
    Ok(())
}

/// A star's label: the directory of a `design.json` (`out/E/design.json` -> `E`), else the file stem.
fn star_label(file: &str) -> String {
    let path = std::path::Path::new(file);
    let name = if path.file_name().is_some_and(|n| n == "design.json") {
        path.parent().and_then(|p| p.file_name())
    } else {
        path.file_stem()
    };
    name.map_or_else(|| file.to_string(), |n| n.to_string_lossy().into_owned())
}

/// Fig. 6: connected circles for both curves (non-uniform red, uniform blue), stars for designs.
fn draw_figure6(f: &Figure6) -> String {
    let max_n = f
        .stars
        .iter()
        .map(|s| s.parts as f64)
        .fold(f.curves.len() as f64, f64::max);
    let top = f
        .curves
        .iter()
        .map(|p| p.non_uniform_bits)
        .chain(f.stars.iter().map(|s| s.entropy_bits))
        .fold(1.0, f64::max);
    let mut plot = Plot::new(
        "Maximum shape complexity vs number of parts (Fig. 6)",
        "number of parts (cells)",
        "curvature entropy (bits)",
        (0.0, max_n + 1.0),
        (0.0, top.ceil()),
    );
    let curve = |select: fn(&ComplexityPoint) -> f64| -> Vec<[f64; 2]> {
        f.curves
            .iter()
            .map(|p| [p.parts as f64, select(p)])
            .collect()
    };
    plot.line(
        &curve(|p| p.non_uniform_bits),
        RED,
        "non-uniform softness",
        true,
    );
    plot.line(&curve(|p| p.uniform_bits), BLUE, "uniform softness", true);
    for s in &f.stars {
        plot.star([s.parts as f64, s.entropy_bits], STAR, &star_label(&s.file));
    }
    plot.to_svg()
}
