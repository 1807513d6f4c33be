//! Figures with text (axes, ticks, labels, legends): written as SVG, rasterized to PNG by resvg
//! with the system's fonts, so both files show the same figure.
use std::fmt::Write;
use std::sync::{Arc, OnceLock};

use super::RenderError;

/// Size of a line-plot figure, px.
const WIDTH: f64 = 800.0;
const HEIGHT: f64 = 500.0;
/// Plot area margins, px: left, right, top, bottom.
const MARGIN: [f64; 4] = [80.0, 210.0, 50.0, 60.0];

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// An RGB colour as an SVG colour string.
pub fn rgb(c: [u8; 3]) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// Blue (0) to yellow (1) through green, a perceptually ordered ramp (viridis-like).
pub fn ramp(t: f64) -> [u8; 3] {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let stops = [
        [68.0, 1.0, 84.0],
        [59.0, 82.0, 139.0],
        [33.0, 145.0, 140.0],
        [94.0, 201.0, 98.0],
        [253.0, 231.0, 37.0],
    ];
    let x = t * (stops.len() - 1) as f64;
    let i = (x.floor() as usize).min(stops.len() - 2);
    let f = x - i as f64;
    let c = |k: usize| (stops[i][k] + (stops[i + 1][k] - stops[i][k]) * f).round() as u8;
    [c(0), c(1), c(2)]
}

/// "Nice" tick values covering [lo, hi].
fn ticks(lo: f64, hi: f64) -> Vec<f64> {
    let span = (hi - lo).abs().max(1e-12);
    let raw = span / 5.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * mag)
        .find(|s| span / s <= 6.0)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

fn tick_label(v: f64) -> String {
    if v != 0.0 && (v.abs() < 1e-2 || v.abs() >= 1e4) {
        format!("{v:.0e}")
    } else {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// A line plot: data in axis units, optionally log-scaled axes.
pub struct Plot {
    title: String,
    x_label: String,
    y_label: String,
    x: (f64, f64),
    y: (f64, f64),
    log_x: bool,
    log_y: bool,
    body: String,
    legend: Vec<(String, String)>,
}

impl Plot {
    /// A plot of the data ranges `x` and `y` (data units, before any log scaling).
    pub fn new(title: &str, x_label: &str, y_label: &str, x: (f64, f64), y: (f64, f64)) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            x,
            y,
            log_x: false,
            log_y: false,
            body: String::new(),
            legend: Vec::new(),
        }
    }

    pub fn log_x(mut self) -> Self {
        self.log_x = true;
        self
    }

    pub fn log_y(mut self) -> Self {
        self.log_y = true;
        self
    }

    fn axis_value(v: f64, log: bool) -> f64 {
        if log {
            v.max(1e-300).log10()
        } else {
            v
        }
    }

    fn range(r: (f64, f64), log: bool) -> (f64, f64) {
        let (a, b) = (Self::axis_value(r.0, log), Self::axis_value(r.1, log));
        if (b - a).abs() < 1e-12 {
            (a - 0.5, b + 0.5)
        } else {
            (a, b)
        }
    }

    fn to_px(&self, p: [f64; 2]) -> (f64, f64) {
        let (x0, x1) = Self::range(self.x, self.log_x);
        let (y0, y1) = Self::range(self.y, self.log_y);
        let (w, h) = (
            WIDTH - MARGIN[0] - MARGIN[1],
            HEIGHT - MARGIN[2] - MARGIN[3],
        );
        let px = MARGIN[0] + (Self::axis_value(p[0], self.log_x) - x0) / (x1 - x0) * w;
        let py = HEIGHT - MARGIN[3] - (Self::axis_value(p[1], self.log_y) - y0) / (y1 - y0) * h;
        (px, py)
    }

    /// A polyline through `points`, with markers when `markers`, and a legend entry.
    pub fn line(&mut self, points: &[[f64; 2]], colour: [u8; 3], label: &str, markers: bool) {
        let pts: Vec<String> = points
            .iter()
            .map(|p| self.to_px(*p))
            .map(|(x, y)| format!("{x:.1},{y:.1}"))
            .collect();
        let c = rgb(colour);
        let _ = writeln!(
            self.body,
            "<polyline points=\"{}\" fill=\"none\" stroke=\"{c}\" stroke-width=\"2\"/>",
            pts.join(" ")
        );
        if markers {
            for p in points {
                let (x, y) = self.to_px(*p);
                let _ = writeln!(self.body, "<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"4\" fill=\"white\" stroke=\"{c}\" stroke-width=\"1.5\"/>");
            }
        }
        if !label.is_empty() {
            self.legend.push((c, label.to_string()));
        }
    }

    /// Vertical bars of `sd[i]` either side of each point, with short caps: a spread.
    pub fn error_bars(&mut self, points: &[[f64; 2]], sd: &[f64], colour: [u8; 3]) {
        let c = rgb(colour);
        for (p, s) in points.iter().zip(sd) {
            let (x, lo) = self.to_px([p[0], p[1] - s]);
            let (_, hi) = self.to_px([p[0], p[1] + s]);
            let _ = writeln!(
                self.body,
                "<path d=\"M{x:.1},{lo:.1}V{hi:.1}M{:.1},{lo:.1}h8M{:.1},{hi:.1}h8\" stroke=\"{c}\" stroke-width=\"1.5\" fill=\"none\"/>",
                x - 4.0,
                x - 4.0
            );
        }
    }

    /// A five-pointed star at `p`, with a text label to its upper left.
    pub fn star(&mut self, p: [f64; 2], colour: [u8; 3], label: &str) {
        let (x, y) = self.to_px(p);
        let pts: Vec<String> = (0..10)
            .map(|k| {
                let r = if k % 2 == 0 { 9.0 } else { 4.0 };
                let a = std::f64::consts::PI * (k as f64 / 5.0 - 0.5);
                format!("{:.1},{:.1}", x + r * a.cos(), y + r * a.sin())
            })
            .collect();
        let _ = writeln!(
            self.body,
            "<polygon points=\"{}\" fill=\"{}\"/>",
            pts.join(" "),
            rgb(colour)
        );
        let _ = writeln!(
            self.body,
            "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"13\" text-anchor=\"end\">{}</text>",
            x - 10.0,
            y - 6.0,
            escape(label)
        );
    }

    pub fn to_svg(&self) -> String {
        let mut s = format!("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{WIDTH}\" height=\"{HEIGHT}\" font-family=\"DejaVu Sans, sans-serif\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n");
        let (l, r, t, b) = (MARGIN[0], WIDTH - MARGIN[1], MARGIN[2], HEIGHT - MARGIN[3]);
        let _ = writeln!(
            s,
            "<text x=\"{:.1}\" y=\"28\" font-size=\"17\" text-anchor=\"middle\">{}</text>",
            (l + r) / 2.0,
            escape(&self.title)
        );
        for (axis, log) in [(0, self.log_x), (1, self.log_y)] {
            let (lo, hi) = Self::range(if axis == 0 { self.x } else { self.y }, log);
            for v in ticks(lo, hi) {
                let value = if log { 10f64.powf(v) } else { v };
                let p = if axis == 0 {
                    [
                        value,
                        if self.log_y {
                            10f64.powf(Self::range(self.y, true).0)
                        } else {
                            self.y.0
                        },
                    ]
                } else {
                    [
                        if self.log_x {
                            10f64.powf(Self::range(self.x, true).0)
                        } else {
                            self.x.0
                        },
                        value,
                    ]
                };
                let (x, y) = self.to_px(p);
                if axis == 0 {
                    let _ = writeln!(s, "<line x1=\"{x:.1}\" y1=\"{t}\" x2=\"{x:.1}\" y2=\"{b}\" stroke=\"#e4e4e4\"/><text x=\"{x:.1}\" y=\"{:.1}\" font-size=\"12\" text-anchor=\"middle\">{}</text>", b + 18.0, tick_label(value));
                } else {
                    let _ = writeln!(s, "<line x1=\"{l}\" y1=\"{y:.1}\" x2=\"{r}\" y2=\"{y:.1}\" stroke=\"#e4e4e4\"/><text x=\"{:.1}\" y=\"{:.1}\" font-size=\"12\" text-anchor=\"end\">{}</text>", l - 6.0, y + 4.0, tick_label(value));
                }
            }
        }
        let _ = writeln!(s, "<rect x=\"{l}\" y=\"{t}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"none\" stroke=\"#444\"/>", r - l, b - t);
        s.push_str(&self.body);
        let _ = writeln!(
            s,
            "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"14\" text-anchor=\"middle\">{}</text>",
            (l + r) / 2.0,
            HEIGHT - 18.0,
            escape(&self.x_label)
        );
        let _ = writeln!(s, "<text transform=\"translate(22 {:.1}) rotate(-90)\" font-size=\"14\" text-anchor=\"middle\">{}</text>", (t + b) / 2.0, escape(&self.y_label));
        for (k, (c, label)) in self.legend.iter().enumerate() {
            let y = t + 10.0 + 20.0 * k as f64;
            let _ = writeln!(s, "<line x1=\"{:.1}\" y1=\"{y:.1}\" x2=\"{:.1}\" y2=\"{y:.1}\" stroke=\"{c}\" stroke-width=\"3\"/><text x=\"{:.1}\" y=\"{:.1}\" font-size=\"12\">{}</text>", r + 12.0, r + 36.0, r + 42.0, y + 4.0, escape(label));
        }
        s.push_str("</svg>\n");
        s
    }
}

/// Heatmap panels side by side (`values[row][col]`, row 0 at the bottom), one colour scale.
pub struct Heatmaps {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    /// Tick labels of the columns and of the rows.
    pub col_labels: Vec<String>,
    pub row_labels: Vec<String>,
    /// Title and values of every panel.
    pub panels: Vec<(String, Vec<Vec<f64>>)>,
    /// Name of the coloured quantity.
    pub value_label: String,
}

impl Heatmaps {
    pub fn to_svg(&self) -> String {
        let (rows, cols) = (self.row_labels.len(), self.col_labels.len());
        let cell = 34.0;
        let (pw, ph) = (cols as f64 * cell, rows as f64 * cell);
        let gap = 40.0;
        let (left, top) = (90.0, 60.0);
        let width = left + self.panels.len() as f64 * (pw + gap) + 110.0;
        let height = top + ph + 80.0;
        let values = self
            .panels
            .iter()
            .flat_map(|p| p.1.iter().flatten().copied());
        let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
        let t = |v: f64| if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
        let mut s = format!("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width:.0}\" height=\"{height:.0}\" font-family=\"DejaVu Sans, sans-serif\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n");
        let _ = writeln!(
            s,
            "<text x=\"{:.1}\" y=\"26\" font-size=\"17\" text-anchor=\"middle\">{}</text>",
            width / 2.0,
            escape(&self.title)
        );
        for (k, (name, grid)) in self.panels.iter().enumerate() {
            let x0 = left + k as f64 * (pw + gap);
            let _ = writeln!(
                s,
                "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"13\" text-anchor=\"middle\">{}</text>",
                x0 + pw / 2.0,
                top - 8.0,
                escape(name)
            );
            for (r, row) in grid.iter().enumerate() {
                for (c, v) in row.iter().enumerate() {
                    let (x, y) = (x0 + c as f64 * cell, top + ph - (r + 1) as f64 * cell);
                    let _ = writeln!(s, "<rect x=\"{x:.1}\" y=\"{y:.1}\" width=\"{cell}\" height=\"{cell}\" fill=\"{}\"><title>{v:.3}</title></rect>", rgb(ramp(t(*v))));
                }
            }
            for (c, label) in self.col_labels.iter().enumerate() {
                let x = x0 + (c as f64 + 0.5) * cell;
                let _ = writeln!(s, "<text transform=\"translate({x:.1} {:.1}) rotate(40)\" font-size=\"10\">{}</text>", top + ph + 12.0, escape(label));
            }
            if k == 0 {
                for (r, label) in self.row_labels.iter().enumerate() {
                    let y = top + ph - (r as f64 + 0.5) * cell + 4.0;
                    let _ = writeln!(s, "<text x=\"{:.1}\" y=\"{y:.1}\" font-size=\"10\" text-anchor=\"end\">{}</text>", x0 - 4.0, escape(label));
                }
            }
        }
        let _ = writeln!(
            s,
            "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"13\" text-anchor=\"middle\">{}</text>",
            left + (self.panels.len() as f64 * (pw + gap) - gap) / 2.0,
            height - 12.0,
            escape(&self.x_label)
        );
        let _ = writeln!(s, "<text transform=\"translate(18 {:.1}) rotate(-90)\" font-size=\"13\" text-anchor=\"middle\">{}</text>", top + ph / 2.0, escape(&self.y_label));
        // Colour bar.
        let bx = width - 80.0;
        for k in 0..20 {
            let y = top + ph - (k + 1) as f64 * ph / 20.0;
            let _ = writeln!(
                s,
                "<rect x=\"{bx:.1}\" y=\"{y:.1}\" width=\"16\" height=\"{:.2}\" fill=\"{}\"/>",
                ph / 20.0 + 0.5,
                rgb(ramp((k as f64 + 0.5) / 20.0))
            );
        }
        let _ = writeln!(
            s,
            "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"11\">{}</text>",
            bx + 20.0,
            top + 8.0,
            tick_label(hi)
        );
        let _ = writeln!(
            s,
            "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"11\">{}</text>",
            bx + 20.0,
            top + ph,
            tick_label(lo)
        );
        let _ = writeln!(
            s,
            "<text x=\"{bx:.1}\" y=\"{:.1}\" font-size=\"11\">{}</text>",
            top - 8.0,
            escape(&self.value_label)
        );
        s.push_str("</svg>\n");
        s
    }
}

/// PNG bytes of an SVG document, rendered with the system's fonts.
pub fn svg_to_png(svg: &str) -> Result<Vec<u8>, RenderError> {
    static FONTS: OnceLock<Arc<resvg::usvg::fontdb::Database>> = OnceLock::new();
    let fonts = FONTS.get_or_init(|| {
        let mut db = resvg::usvg::fontdb::Database::new();
        db.load_system_fonts();
        Arc::new(db)
    });
    let options = resvg::usvg::Options {
        fontdb: fonts.clone(),
        ..Default::default()
    };
    let tree = resvg::usvg::Tree::from_str(svg, &options)
        .map_err(|e| RenderError::Encode(e.to_string()))?;
    let size = tree.size().to_int_size();
    let mut pixmap =
        tiny_skia::Pixmap::new(size.width(), size.height()).ok_or(RenderError::Size {
            width: size.width(),
            height: size.height(),
        })?;
    resvg::render(
        &tree,
        tiny_skia::Transform::identity(),
        &mut pixmap.as_mut(),
    );
    pixmap
        .encode_png()
        .map_err(|e| RenderError::Encode(e.to_string()))
}
