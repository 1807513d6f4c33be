//! `softfold entropy`: curvature entropy of a folded chain (paper Supp. 3), and `--figure6`,
//! the theoretical maximum complexity against the number of parts (paper Fig. 6).
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use serde::Serialize;
use serde_json::Value;

use softfold::render::plot::{Canvas, Rgba};
use softfold::shape::{
    curvature_entropy, max_entropy_curves, turning_angles, ComplexityPoint, Entropy, PolylineFile,
};

use super::output::write_atomic;

/// Bin widths, degrees, at which the entropy is always also reported, to show its dependence.
const COMPARED_BIN_WIDTHS_DEG: [f64; 3] = [2.0, 5.0, 10.0];
/// Longest chain `--figure6` computes (the uniform curve's exact search grows as n^3).
const MAX_FIGURE_PARTS: usize = 64;
const RED: Rgba = [205, 40, 40, 255];
const BLUE: Rgba = [40, 80, 210, 255];
const STAR: Rgba = [240, 170, 0, 255];
const INK: Rgba = [0, 0, 0, 255];
const GRID: Rgba = [225, 225, 225, 255];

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
    if !(args.bins_deg > 0.0 && args.bins_deg <= 360.0) {
        bail!("--bins-deg must be in (0, 360], got {}", args.bins_deg);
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
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_report(&report, h.samples);
    }
    Ok(())
}

fn entropy_deg(angles: &[f64], bin_deg: f64) -> Entropy {
    curvature_entropy(angles, bin_deg.to_radians())
}

fn print_report(r: &Report, samples: usize) {
    println!(
        "{}: {} with {} cell centres{}, {samples} turning angles",
        r.file,
        r.source,
        r.cells,
        if r.closed { " (closed)" } else { "" }
    );
    println!(
        "bins       {} deg wide, centred on multiples of {} deg (0 deg is mid-bin)",
        r.bin_width_deg, r.bin_width_deg
    );
    println!(
        "entropy    {:.4} bits ({:.4} nats)",
        r.entropy_bits, r.entropy_nats
    );
    let rows: Vec<String> = r
        .by_bin_width
        .iter()
        .map(|b| format!("{} deg: {:.4} bits", b.bin_width_deg, b.entropy_bits))
        .collect();
    println!("by width   {}", rows.join(", "));
    let angles: Vec<String> = r
        .turning_angles_deg
        .iter()
        .map(|a| format!("{a:.1}"))
        .collect();
    println!("turns deg  [{}]", angles.join(", "));
}

/// Reads cell centres from a simulation result, a design or a polyline, told apart by their
/// fields.
fn read_centres(path: &Path) -> Result<Centres> {
    let name = path.display();
    let text = std::fs::read_to_string(path).with_context(|| format!("{name}: cannot read"))?;
    let value: Value = serde_json::from_str(&text).with_context(|| format!("{name}: not JSON"))?;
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
        write_atomic(png, &draw_figure6(&figure)?)?;
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&figure)?);
    } else {
        println!("parts  non-uniform bits  uniform bits  uniform distinct angles");
        for p in &figure.curves {
            println!(
                "{:>5}  {:>16.4}  {:>12.4}  {:>23}",
                p.parts, p.non_uniform_bits, p.uniform_bits, p.uniform_distinct
            );
        }
        for s in &figure.stars {
            println!(
                "star   {} : {} parts, {:.4} bits",
                s.file, s.parts, s.entropy_bits
            );
        }
    }
    Ok(())
}

/// Fig. 6 as a PNG: connected circles for both curves (non-uniform red, uniform blue), stars
/// for designs, integer grid and ticks on both axes (no text: tiny-skia draws none).
fn draw_figure6(f: &Figure6) -> Result<Vec<u8>> {
    let max_n = f.curves.len() as f64;
    let top = f
        .curves
        .iter()
        .map(|p| p.non_uniform_bits)
        .chain(f.stars.iter().map(|s| s.entropy_bits))
        .fold(1.0, f64::max)
        .ceil();
    let right = f.stars.iter().map(|s| s.parts as f64).fold(max_n, f64::max);
    let mut c = Canvas::new(720, 480, [[0.0, 0.0], [right + 1.0, top]], 40.0, false)?;
    let (ox, oy) = c.to_px([0.0, 0.0]);
    let (ex, ey) = c.to_px([right + 1.0, top]);
    for n in 1..=(right as usize) {
        let (x, _) = c.to_px([n as f64, 0.0]);
        c.rect_px(x - 0.5, ey, 1.0, oy - ey, GRID);
        c.rect_px(x - 1.0, oy, 2.0, if n % 5 == 0 { 12.0 } else { 7.0 }, INK);
    }
    for b in 1..=(top as usize) {
        let (_, y) = c.to_px([0.0, b as f64]);
        c.rect_px(ox, y - 0.5, ex - ox, 1.0, GRID);
        c.rect_px(ox - 8.0, y - 1.0, 8.0, 2.0, INK);
    }
    c.rect_px(ox - 1.0, ey, 2.0, oy - ey, INK);
    c.rect_px(ox, oy - 1.0, ex - ox, 2.0, INK);
    let curve = |select: fn(&ComplexityPoint) -> f64| -> Vec<[f64; 2]> {
        f.curves
            .iter()
            .map(|p| [p.parts as f64, select(p)])
            .collect()
    };
    for (points, colour) in [
        (curve(|p| p.non_uniform_bits), RED),
        (curve(|p| p.uniform_bits), BLUE),
    ] {
        c.polyline(&points, false, colour, 2.0);
        for p in &points {
            let (x, y) = c.to_px(*p);
            c.circle_px(x, y, 5.0, [255, 255, 255, 255], true);
            c.circle_px(x, y, 5.0, colour, false);
        }
    }
    for s in &f.stars {
        let (x, y) = c.to_px([s.parts as f64, s.entropy_bits]);
        c.star_px(x, y, 10.0, STAR);
    }
    // Legend swatches, top left: red = non-uniform, blue = uniform.
    c.rect_px(ox + 20.0, ey + 10.0, 30.0, 4.0, RED);
    c.rect_px(ox + 20.0, ey + 24.0, 30.0, 4.0, BLUE);
    Ok(c.encode_png()?)
}
