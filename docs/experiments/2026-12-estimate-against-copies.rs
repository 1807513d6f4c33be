//! The fold table's prediction of a design's simulated copies, copy by copy, with each suspected
//! cause switched off (docs/experiments/2026-12-estimate-against-copies.md). Not built: copy it
//! to src/design/estimate_scratch.rs and declare it at the end of src/design/estimate.rs with
//! `#[cfg(test)] #[path = "estimate_scratch.rs"] mod scratch;`, then
//! `ROB=e32/design.json cargo test --lib design::estimate::scratch -- --ignored --nocapture`.
use super::*;
use crate::characterize::FoldModel;
use crate::design::layout::Layout;
use crate::design::placement::Placement;
use crate::design::verify::shape_score;
use crate::shape::Target;
use crate::sim::FoldDirection;
use serde_json::Value;

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap()
}

#[test]
#[ignore]
fn scratch_copies() {
    let path = std::env::var("ROB").unwrap_or("/tmp/rob32/design.json".into());
    let d: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let name = d["target"]["name"].as_str().unwrap().to_string();
    let target = Target::load(&name).unwrap();
    let cfg: DesignConfig = serde_json::from_value(d["parameters"].clone()).unwrap();
    let cells = d["cells"].as_array().unwrap();
    let trim: [f64; 2] = serde_json::from_value(d["target"]["path_trim_pitches"].clone()).unwrap();
    let force = num(&d["magnet_force_n"]);
    let layout = Layout::new(&target, cells.len(), trim, force).unwrap();
    let directions: Vec<FoldDirection> = serde_json::from_value(d["directions"].clone()).unwrap();
    let softness: Vec<f64> = cells.iter().map(|c| num(&c["softness"])).collect();
    let log_c: Vec<f64> = softness
        .iter()
        .map(|&s| pressure_constant_for_softness(s).unwrap().ln())
        .collect();
    let v = &d["verification"];
    let placed = ShapeScore {
        centers_target: serde_json::from_value(v["centers_target"].clone()).unwrap(),
        cell_radius_target: num(&v["cell_radius_target"]),
        rmsd_pitch: num(&v["rmsd_pitch"]),
        hausdorff_pitch: num(&v["hausdorff_pitch"]),
        hausdorff_farthest_target: [0.0; 2],
        iou: num(&v["iou"]),
        membrane_iou: None,
        deepest_uncovered: None,
        entropy_bits: 0.0,
        scale_factor: 1.0,
    };
    let candidate = Candidate { layout: 0, directions, log_c };
    let model = FoldModel::builtin().unwrap();
    let search = Search {
        model,
        layouts: vec![layout.clone()],
        centreline: target.centreline_polylines(),
        target: &target,
        cfg: &cfg,
        rest_pitch_m: cfg.sim.rest_pitch(),
    };
    let judged = Judged { candidate: &candidate, placed: &placed, scale: num(&d["target"]["scale_target_per_m"]) };
    let m = CopyModel::new(&search, judged).unwrap();
    let (c_lo, c_hi) = model.pressure_constant_range();
    eprintln!("table C range {c_lo} .. {c_hi}; softness range {:?}", (softness_for_pressure_constant(c_hi), softness_for_pressure_constant(c_lo)));
    let goal = cfg.placement().goal.unwrap();
    let fixed = Placement { scale_range: (1.0, 1.0), goal: Some(goal) };
    let radius = placed.cell_radius_target;
    let ctx = (layout.pitch, search.centreline.as_slice(), &target);
    let measure = |c: &[[f64; 2]]| {
        let h = hausdorff(c, &search.centreline) / layout.pitch;
        (h, disc_coverage(c, radius, &target, false).iou)
    };
    // Variants of scoring a laid copy.
    let variants = |moved: &[[f64; 2]]| -> [(f64, f64); 4] {
        let raw = measure(moved);
        let miss = !cfg.within_tolerance(raw.0, raw.1);
        let r1 = if miss { measure(&refine_pose(moved, radius, &goal, ctx, 1)) } else { raw };
        let r4 = if miss { measure(&refine_pose(moved, radius, &goal, ctx, 4)) } else { raw };
        let s = shape_score(moved, radius, fixed, &layout, &target).unwrap();
        [raw, r1, r4, (s.hausdorff_pitch, s.iou)]
    };
    let names = ["laid", "r1(base)", "r4", "fullfit"];
    let copies = d["robustness"]["simulated"]["per_copy"].as_array().unwrap();
    let draws: Vec<SpreadDraw> = copies.iter().map(|c| {
        let d = &c["draw"];
        let v = |k: &str| -> Vec<f64> { d[k].as_array().unwrap().iter().map(num).collect() };
        SpreadDraw {
            softness_factor: v("softness_factor"),
            magnet_force_factor: num(&d["magnet_force_factor"]),
            release_deg: v("release_deg"),
            drag_rate_per_s: num(&d["drag_rate_per_s"]),
            pivot_damping_rate_per_s: num(&d["pivot_damping_rate_per_s"]),
        }
    }).collect();
    let ncells = softness.len();
    let end: Vec<usize> = (0..ncells).filter(|&i| {
        let c = pressure_constant_for_softness(softness[i]).unwrap();
        c <= c_lo * 1.0001
    }).collect();
    eprintln!("end cells {end:?}");
    let mut within = [0usize; 8];
    let mut sim_within = 0;
    let mut rows = Vec::new();
    println!("copy force  nsofter sim_h  sim_iou | laid_h laid_iou | r1_h r1_iou | r4_h r4_iou | fit_h fit_iou | fonly_iou sonly_iou | in sim/r1/r4/fit");
    for (i, (c, dr)) in copies.iter().zip(&draws).enumerate() {
        let (sh, si) = (num(&c["hausdorff_pitch"]), num(&c["iou"]));
        let (moved, _) = m.laid_copy(dr).unwrap();
        let vs = variants(&moved);
        let mut fonly = dr.clone();
        fonly.softness_factor = vec![1.0; ncells];
        let mut sonly = dr.clone();
        sonly.magnet_force_factor = 1.0;
        let fo = variants(&m.laid_copy(&fonly).unwrap().0)[3];
        let so = variants(&m.laid_copy(&sonly).unwrap().0)[3];
        let softer = end.iter().filter(|&&k| dr.softness_factor[k] > 1.0).count();
        let sw = cfg.within_tolerance(sh, si);
        sim_within += sw as usize;
        let ins: Vec<bool> = vs.iter().map(|(h, u)| cfg.within_tolerance(*h, *u)).collect();
        for (k, b) in ins.iter().enumerate() { within[k] += *b as usize; }
        within[4] += cfg.within_tolerance(fo.0, fo.1) as usize;
        within[5] += cfg.within_tolerance(so.0, so.1) as usize;
        println!("{i:>3} {:.3} {softer} {sh:.4} {si:.4} | {:.4} {:.4} | {:.4} {:.4} | {:.4} {:.4} | {:.4} {:.4} | {:.4} {:.4} | {} {}{}{}{}",
            dr.magnet_force_factor, vs[0].0, vs[0].1, vs[1].0, vs[1].1, vs[2].0, vs[2].1, vs[3].0, vs[3].1, fo.1, so.1,
            sw as u8, ins[0] as u8, ins[1] as u8, ins[2] as u8, ins[3] as u8);
        rows.push((dr.magnet_force_factor, softer, sh, si, vs, fo, so));
    }
    println!("sim within {sim_within}/32; {names:?} within {:?}; force-only fit {} softness-only fit {}", &within[..4], within[4], within[5]);
    for (k, n) in names.iter().enumerate() {
        let n_ = rows.len() as f64;
        let di: Vec<f64> = rows.iter().map(|r| r.3 - r.4[k].1).collect();
        let dh: Vec<f64> = rows.iter().map(|r| r.2 - r.4[k].0).collect();
        let mi = di.iter().sum::<f64>() / n_;
        let mh = dh.iter().sum::<f64>() / n_;
        let sdi = standard_deviation(&di);
        let sdh = standard_deviation(&dh);
        let f: Vec<f64> = rows.iter().map(|r| r.0 - 1.0).collect();
        let pi = parabola(&f, &di);
        let ns: Vec<f64> = rows.iter().map(|r| r.1 as f64).collect();
        let cs = corr(&ns, &di);
        println!("{n}: sim-table IoU mean {mi:+.4} sd {sdi:.4}; H mean {mh:+.4} sd {sdh:.4}; IoU residual vs force parabola b {:+.3} c {:+.3}; corr(residual IoU, #end cells softer) {cs:+.3}", pi[0], pi[1]);
    }
    let f: Vec<f64> = rows.iter().map(|r| r.0 - 1.0).collect();
    let si: Vec<f64> = rows.iter().map(|r| r.3).collect();
    let ti: Vec<f64> = rows.iter().map(|r| r.4[3].1).collect();
    let fo: Vec<f64> = rows.iter().map(|r| r.5 .1).collect();
    println!("sim IoU vs force parabola {:?}; table fullfit {:?}; force-only fullfit {:?}", parabola(&f, &si), parabola(&f, &ti), parabola(&f, &fo));
    // Turning per joint: the simulated copies' change from the verified fold against the table's.
    let verified: Vec<f64> = d["turning"].as_array().unwrap().iter().map(|t| num(&t["verified_deg"])).collect();
    let c0: Vec<f64> = candidate.log_c.iter().map(|x| x.exp()).collect();
    let nominal = model.predict_centres(&c0, &candidate.directions, force, search.rest_pitch_m).unwrap();
    let tn: Vec<f64> = crate::shape::turning_angles(&nominal, false).iter().map(|t| t.to_degrees()).collect();
    println!("table nominal turning {:?}", tn.iter().map(|t| format!("{t:.1}")).collect::<Vec<_>>());
    println!("verified turning      {:?}", verified.iter().map(|t| format!("{t:.1}")).collect::<Vec<_>>());
    let nj = verified.len();
    let mut sim_dt = vec![Vec::new(); nj];
    let mut tab_dt = vec![Vec::new(); nj];
    for (c, dr) in copies.iter().zip(&draws) {
        let st: Vec<f64> = c["turning_deg"].as_array().unwrap().iter().map(num).collect();
        let mut cc = Vec::new();
        for (k, x) in candidate.log_c.iter().enumerate() {
            let wanted = pressure_constant_for_softness(softness_for_pressure_constant(x.exp()) * dr.softness_factor[k]).unwrap();
            cc.push(wanted.clamp(c_lo, c_hi));
        }
        let p = model.predict_centres(&cc, &candidate.directions, force * dr.magnet_force_factor, search.rest_pitch_m).unwrap();
        let tt: Vec<f64> = crate::shape::turning_angles(&p, false).iter().map(|t| t.to_degrees()).collect();
        for j in 0..nj {
            sim_dt[j].push(st[j] - verified[j]);
            tab_dt[j].push(tt[j] - tn[j]);
        }
    }
    println!("joint(cell) | sim dturn mean sd | table dturn mean sd | slope sim~table | corr");
    for j in 0..nj {
        let n_ = sim_dt[j].len() as f64;
        let ms = sim_dt[j].iter().sum::<f64>() / n_;
        let mt = tab_dt[j].iter().sum::<f64>() / n_;
        let cov: f64 = sim_dt[j].iter().zip(&tab_dt[j]).map(|(a, b)| (a - ms) * (b - mt)).sum::<f64>() / n_;
        let vt = standard_deviation(&tab_dt[j]).powi(2);
        println!("{:>2} | {ms:+.2} {:.2} | {mt:+.2} {:.2} | {:.2} | {:+.2}", j + 1, standard_deviation(&sim_dt[j]), standard_deviation(&tab_dt[j]), cov / vt, corr(&sim_dt[j], &tab_dt[j]));
    }
    // Joints 6 and 7 (cells 6, 7): residual against end cells' softness.
    for j in [5usize, 6] {
        let res: Vec<f64> = sim_dt[j].iter().zip(&tab_dt[j]).map(|(a, b)| a - b).collect();
        for k in end.iter() {
            let f: Vec<f64> = draws.iter().map(|d| (d.softness_factor[*k] - 1.0).max(0.0)).collect();
            print!("joint {} residual vs cell {k} softer-excess corr {:+.2}; ", j + 1, corr(&f, &res));
        }
        println!();
    }
    // No clamping: the end cells drawn softer extrapolated by the table's last interval.
    let lay = |copy: &[[f64; 2]]| -> Vec<[f64; 2]> {
        let onto = kabsch(copy, &m.nominal).unwrap();
        let (sin, cos) = m.angle.sin_cos();
        let sc = m.judged.scale;
        copy.iter().zip(&m.nominal).zip(&m.centres).map(|((&p, n), v)| {
            let q = onto.apply(p);
            let (dx, dy) = (sc * (q[0] - n[0]), sc * (q[1] - n[1]));
            [v[0] + cos * dx - sin * dy, v[1] + sin * dx + cos * dy]
        }).collect()
    };
    let predict_f = |f: &[f64], ff: f64| -> Vec<[f64; 2]> {
        let cc: Vec<f64> = candidate.log_c.iter().zip(f).map(|(x, f)| {
            pressure_constant_for_softness(softness_for_pressure_constant(x.exp()) * f).unwrap().clamp(c_lo, c_hi)
        }).collect();
        model.predict_centres(&cc, &candidate.directions, force * ff, search.rest_pitch_m).unwrap()
    };
    let extrapolated = |dr: &SpreadDraw| -> Vec<[f64; 2]> {
        let base = predict_f(&dr.softness_factor, dr.magnet_force_factor);
        let mut out = base.clone();
        for &k in &end {
            let fk = dr.softness_factor[k];
            if fk > 1.0 {
                let mut g = dr.softness_factor.clone();
                g[k] = 1.0 / fk;
                let mirrored = predict_f(&g, dr.magnet_force_factor);
                for (o, (b, mm)) in out.iter_mut().zip(base.iter().zip(&mirrored)) {
                    o[0] += b[0] - mm[0];
                    o[1] += b[1] - mm[1];
                }
            }
        }
        out
    };
    // Linear in the factors, by secants across the spread (one-sided where the table ends).
    let h = cfg.spread.softness_rel;
    let hf = cfg.spread.magnet_force_rel;
    let ones = vec![1.0; ncells];
    let p0 = predict_f(&ones, 1.0);
    let sec = |lo: Vec<[f64; 2]>, hi: Vec<[f64; 2]>, width: f64| -> Vec<[f64; 2]> {
        lo.iter().zip(&hi).map(|(a, b)| [(b[0] - a[0]) / width, (b[1] - a[1]) / width]).collect()
    };
    let mut secants = Vec::new();
    for k in 0..ncells {
        let mut lo = ones.clone(); lo[k] = 1.0 - h;
        let mut hi = ones.clone(); hi[k] = 1.0 + h;
        if end.contains(&k) { secants.push(sec(predict_f(&lo, 1.0), p0.clone(), h)); }
        else { secants.push(sec(predict_f(&lo, 1.0), predict_f(&hi, 1.0), 2.0 * h)); }
    }
    let fsec = sec(predict_f(&ones, 1.0 - hf), predict_f(&ones, 1.0 + hf), 2.0 * hf);
    let linear = |dr: &SpreadDraw| -> Vec<[f64; 2]> {
        let mut out = p0.clone();
        for (k, sk) in secants.iter().enumerate() {
            let x = dr.softness_factor[k] - 1.0;
            for (o, d) in out.iter_mut().zip(sk) { o[0] += d[0] * x; o[1] += d[1] * x; }
        }
        let x = dr.magnet_force_factor - 1.0;
        for (o, d) in out.iter_mut().zip(&fsec) { o[0] += d[0] * x; o[1] += d[1] * x; }
        out
    };
    for (label, f) in [("secant-linear", &linear as &dyn Fn(&SpreadDraw) -> Vec<[f64; 2]>)] {
        let mut w = 0; let mut res = Vec::new();
        for (c, dr) in copies.iter().zip(&draws) {
            let v = variants(&lay(&f(dr)))[1];
            w += cfg.within_tolerance(v.0, v.1) as usize;
            res.push(num(&c["iou"]) - v.1);
        }
        let fo: Vec<f64> = draws.iter().map(|d| d.magnet_force_factor - 1.0).collect();
        println!("{label}: 32 copies within {w}; sim-table IoU mean {:+.4} sd {:.4}; residual vs force parabola {:?}", res.iter().sum::<f64>() / 32.0, standard_deviation(&res), parabola(&fo, &res));
        let ed = draws_fn(&cfg, ncells);
        let e = ed.iter().filter(|dr| { let v = variants(&lay(&f(dr)))[1]; cfg.within_tolerance(v.0, v.1) }).count();
        println!("{label}: 500 estimate copies within {e}");
    }
    let mut xw = 0;
    let mut xres = Vec::new();
    for (c, dr) in copies.iter().zip(&draws) {
        let v = variants(&lay(&extrapolated(dr)))[1];
        xw += cfg.within_tolerance(v.0, v.1) as usize;
        xres.push(num(&c["iou"]) - v.1);
    }
    {
        let drag: Vec<f64> = draws.iter().map(|d| d.drag_rate_per_s).collect();
        let piv: Vec<f64> = draws.iter().map(|d| d.pivot_damping_rate_per_s.ln()).collect();
        let rel: Vec<f64> = draws.iter().map(|d| d.release_deg.iter().map(|r| r.abs()).sum()).collect();
        let fo: Vec<f64> = draws.iter().map(|d| d.magnet_force_factor).collect();
        println!("residual (extrapolated) corr: drag {:+.2} ln pivot {:+.2} sum|release| {:+.2} force {:+.2}", corr(&drag, &xres), corr(&piv, &xres), corr(&rel, &xres), corr(&fo, &xres));
        let per: Vec<String> = (0..ncells).map(|k| { let f: Vec<f64> = draws.iter().map(|d| d.softness_factor[k]).collect(); format!("{k}:{:+.2}", corr(&f, &xres)) }).collect();
        println!("residual corr with softness factor per cell {per:?}");
        let slope = |x: &[f64], y: &[f64]| { let n = x.len() as f64; let mx = x.iter().sum::<f64>() / n; let my = y.iter().sum::<f64>() / n;
            x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum::<f64>() / x.iter().map(|a| (a - mx).powi(2)).sum::<f64>() };
        let per: Vec<String> = (0..nj).map(|j| format!("j{}: sim {:+.1} table {:+.1}", j + 1, slope(&fo, &sim_dt[j]) * 0.1, slope(&fo, &tab_dt[j]) * 0.1)).collect();
        println!("dturn per +10 % force {per:?}");
        for j in 0..nj {
            let r: Vec<f64> = sim_dt[j].iter().zip(&tab_dt[j]).map(|(a, b)| a - b).collect();
            print!("j{} drag {:+.2} piv {:+.2} | ", j + 1, corr(&drag, &r), corr(&piv, &r));
        }
        println!();
    }
    println!("extrapolated end cells: 32 copies within {xw}; sim-table IoU mean {:+.4} sd {:.4}", xres.iter().sum::<f64>() / 32.0, standard_deviation(&xres));
    let ed = draws_fn(&cfg, ncells);
    let xe = ed.iter().filter(|dr| { let v = variants(&lay(&extrapolated(dr)))[1]; cfg.within_tolerance(v.0, v.1) }).count();
    println!("extrapolated end cells: 500 estimate copies within {xe}");
    // The 500 estimate draws under each variant.
    let ed = draws_fn(&cfg, ncells);
    let mut w = [0usize; 4];
    let mut clamped = 0;
    for dr in &ed {
        let (moved, c) = m.laid_copy(dr).unwrap();
        clamped += c;
        let vs = variants(&moved);
        for k in 0..4 { w[k] += cfg.within_tolerance(vs[k].0, vs[k].1) as usize; }
    }
    println!("estimate draws {}: within {names:?} {w:?} clamped {clamped}", ed.len());
}

fn draws_fn(cfg: &DesignConfig, n: usize) -> Vec<SpreadDraw> {
    draws(&cfg.spread, n, cfg.estimate_samples, (cfg.seed, ESTIMATE_STREAM))
}

fn corr(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let mx = x.iter().sum::<f64>() / n;
    let my = y.iter().sum::<f64>() / n;
    let (mut a, mut b, mut c) = (0.0, 0.0, 0.0);
    for (p, q) in x.iter().zip(y) { a += (p - mx) * (q - my); b += (p - mx).powi(2); c += (q - my).powi(2); }
    a / (b * c).sqrt()
}
