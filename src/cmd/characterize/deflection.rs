//! `softfold characterize deflection`: the single cell's deflection under a point load (paper
//! Fig. S1) and the pressure constant of every softness preset.
use std::path::PathBuf;

use anyhow::Result;
use serde::Serialize;

use super::min_max;
use crate::cmd::output::{check_outputs, write_figure, write_json};
use crate::cmd::progress;
use softfold::characterize::calibration::{self, DeflectionCurve, PresetCalibration};
use softfold::render::figure::{ramp, Plot};
use softfold::sim::SimConfig;

#[derive(Serialize)]
struct DeflectionReport {
    softfold_version: &'static str,
    seed: Option<u64>,
    sim: SimConfig,
    window: calibration::Window,
    curves: Vec<DeflectionCurve>,
    /// Pressure constant giving each preset its Table S1 softness, interpolated log-log.
    presets: std::collections::BTreeMap<&'static str, PresetCalibration>,
}

pub(super) fn deflection(out: &Option<PathBuf>, png: &Option<PathBuf>) -> Result<()> {
    check_outputs(out.as_deref(), png.as_deref())?;
    let window = calibration::Window::default();
    let constants = calibration::sweep_pressure_constants();
    let bar = progress::bar(constants.len() as u64, "deflection");
    let curves = calibration::measure_curves(&constants, &window, &|| bar.inc(1))?;
    bar.finish_and_clear();
    eprintln!("{:>10} {:>14}", "C (N)", "softness (m/N)");
    for c in &curves {
        eprintln!(
            "{:>10.2} {:>14.4e}",
            c.pressure_constant, c.softness_m_per_n
        );
    }
    let mut presets = std::collections::BTreeMap::new();
    for (p, preset) in calibration::calibrate_presets(&curves, &window)? {
        eprintln!(
            "preset {:<9} softness {:.1e} m/N -> C = {:.1} N, measured again {:.3e} m/N",
            p.name(),
            preset.softness_m_per_n,
            preset.pressure_constant,
            preset.measured_softness_m_per_n
        );
        presets.insert(p.name(), preset);
    }
    if let Some(path) = png {
        write_figure(path, &deflection_figure(&curves, &presets))?;
    }
    if let Some(path) = out {
        let report = DeflectionReport {
            softfold_version: env!("CARGO_PKG_VERSION"),
            seed: None,
            sim: calibration::calibration_config(),
            window,
            curves,
            presets,
        };
        write_json(path, &report)?;
    }
    Ok(())
}

fn deflection_figure(
    curves: &[DeflectionCurve],
    presets: &std::collections::BTreeMap<&'static str, PresetCalibration>,
) -> String {
    let all = || curves.iter().flat_map(|c| c.points.iter());
    let (dlo, dhi) = min_max(all().map(|p| p.deflection_m));
    let (flo, fhi) = min_max(all().map(|p| p.force_n));
    let mut plot = Plot::new(
        "Force-deflection of single cells (Fig. S1b)",
        "deflection (simulation m)",
        "force (N)",
        (dlo, dhi),
        (flo, fhi),
    )
    .log_y();
    for (i, c) in curves.iter().enumerate() {
        let points: Vec<[f64; 2]> = c
            .points
            .iter()
            .map(|p| [p.deflection_m, p.force_n])
            .collect();
        let label = format!(
            "C={:.0} N: {:.1e} m/N",
            c.pressure_constant, c.softness_m_per_n
        );
        plot.line(
            &points,
            ramp(i as f64 / (curves.len() - 1).max(1) as f64),
            &label,
            true,
        );
    }
    // The presets, each marked at the end of its own (re-measured) curve.
    for (name, preset) in presets {
        if let Some(last) = preset.points.last() {
            plot.star([last.deflection_m, last.force_n], [214, 39, 40], name);
        }
    }
    plot.to_svg()
}
