//! Softness assignment by convex QP (clarabel): given the fold directions, choose every cell's
//! pressure constant so that the fold model's turning angles match the required ones, through a
//! local linearization of the model, re-linearized a few times.
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus,
};

use crate::characterize::FoldModel;
use crate::sim::FoldDirection;

use super::DesignError;

/// Weights of the QP, in (degrees of turning error)^2 per unit of (ln C)^2.
#[derive(Clone, Copy, Debug)]
pub struct QpWeights {
    /// Penalty on differences of ln C between neighbouring cells (a little smoothness).
    pub smoothness: f64,
    /// Penalty on moving ln C away from the linearization point (keeps each step local).
    pub trust: f64,
}

/// What stays fixed while softness is assigned.
#[derive(Clone, Copy)]
pub struct SoftnessProblem<'a> {
    pub model: &'a FoldModel,
    /// Bounds of ln C.
    pub bounds: (f64, f64),
    pub magnet_force_n: f64,
    pub weights: QpWeights,
}

/// Step of ln C for the finite-difference gradient of the fold model.
const GRADIENT_STEP: f64 = 1e-3;

/// Turning angle (deg) at interior cell `i` for the pressure constants `exp(x)`.
fn turning(
    model: &FoldModel,
    dirs: &[FoldDirection],
    x: &[f64],
    i: usize,
    force: f64,
) -> Result<f64, DesignError> {
    let c = [x[i - 1].exp(), x[i].exp(), x[i + 1].exp()];
    Ok(model.triple(dirs[i - 1], dirs[i], c, force)?.turning_deg)
}

/// Re-linearizes `iterations` times and returns the ln C per cell within `[lo, hi]`.
/// `required_deg[i]` is the turning wanted at cell i (ignored at the two end cells).
pub fn assign_softness(
    problem: &SoftnessProblem,
    dirs: &[FoldDirection],
    required_deg: &[f64],
    start: &[f64],
    iterations: usize,
) -> Result<Vec<f64>, DesignError> {
    let SoftnessProblem {
        model,
        bounds,
        magnet_force_n: force,
        weights,
    } = *problem;
    let n = start.len();
    let mut x: Vec<f64> = start.iter().map(|v| v.clamp(bounds.0, bounds.1)).collect();
    if n < 3 {
        return Ok(x);
    }
    for _ in 0..iterations {
        // Rows a_i . x + b_i = linearized turning error at interior cell i.
        let mut rows = Vec::with_capacity(n - 2);
        for i in 1..n - 1 {
            let t0 = turning(model, dirs, &x, i, force)?;
            let mut a = [0.0; 3];
            for (k, slot) in a.iter_mut().enumerate() {
                let j = i - 1 + k;
                let mut xp = x.clone();
                // One-sided at the bounds so that the table is never queried outside its range.
                let h = if x[j] + GRADIENT_STEP <= bounds.1 {
                    GRADIENT_STEP
                } else {
                    -GRADIENT_STEP
                };
                xp[j] += h;
                *slot = (turning(model, dirs, &xp, i, force)? - t0) / h;
            }
            let b = t0 - required_deg[i] - (0..3).map(|k| a[k] * x[i - 1 + k]).sum::<f64>();
            rows.push((i - 1, a, b));
        }
        x = solve_qp(n, &rows, &x, bounds, weights)?;
    }
    Ok(x)
}

/// Minimizes sum (a.x + b)^2 + smoothness * sum (x_k - x_k+1)^2 + trust * |x - x0|^2 within bounds.
fn solve_qp(
    n: usize,
    rows: &[(usize, [f64; 3], f64)],
    x0: &[f64],
    bounds: (f64, f64),
    w: QpWeights,
) -> Result<Vec<f64>, DesignError> {
    let mut p = vec![vec![0.0; n]; n];
    let mut q = vec![0.0; n];
    for &(start, a, b) in rows {
        for r in 0..3 {
            for c in 0..3 {
                p[start + r][start + c] += 2.0 * a[r] * a[c];
            }
            q[start + r] += 2.0 * a[r] * b;
        }
    }
    for k in 0..n - 1 {
        p[k][k] += 2.0 * w.smoothness;
        p[k + 1][k + 1] += 2.0 * w.smoothness;
        p[k][k + 1] -= 2.0 * w.smoothness;
        p[k + 1][k] -= 2.0 * w.smoothness;
    }
    for k in 0..n {
        p[k][k] += 2.0 * w.trust;
        q[k] -= 2.0 * w.trust * x0[k];
    }
    // clarabel takes the upper triangle of P.
    let upper: Vec<Vec<f64>> = (0..n)
        .map(|r| (0..n).map(|c| if c >= r { p[r][c] } else { 0.0 }).collect())
        .collect();
    let p = CscMatrix::from(&upper);
    // x <= hi and -x <= -lo.
    let a_rows: Vec<Vec<f64>> = (0..2 * n)
        .map(|r| {
            (0..n)
                .map(|c| {
                    if r % n == c {
                        if r < n {
                            1.0
                        } else {
                            -1.0
                        }
                    } else {
                        0.0
                    }
                })
                .collect()
        })
        .collect();
    let a = CscMatrix::from(&a_rows);
    let b: Vec<f64> = (0..2 * n)
        .map(|r| if r < n { bounds.1 } else { -bounds.0 })
        .collect();
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .build()
        .map_err(|e| DesignError::Qp(format!("{e:?}")))?;
    let mut solver = DefaultSolver::new(&p, &q, &a, &b, &[NonnegativeConeT(2 * n)], settings)
        .map_err(|e| DesignError::Qp(format!("{e:?}")))?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Ok(solver
            .solution
            .x
            .iter()
            .map(|v| v.clamp(bounds.0, bounds.1))
            .collect()),
        status => Err(DesignError::Qp(format!(
            "softness QP did not solve: {status:?}"
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::DEFAULT_MAGNET_FORCE_N;
    use FoldDirection::{Down, Up};

    const LOOSE: (f64, f64) = (-10.0, 10.0);

    fn weights(smoothness: f64, trust: f64) -> QpWeights {
        QpWeights { smoothness, trust }
    }

    /// One row asks x1 = 2: with a trust weight t about x0 = 0 the minimum of
    /// (x1 - 2)^2 + t |x|^2 is x1 = 2 / (1 + t), and a bound below it holds x1 at the bound.
    #[test]
    fn the_qp_minimizes_the_linearized_error_within_the_bounds() {
        let rows = [(0, [0.0, 1.0, 0.0], -2.0)];
        let x = solve_qp(3, &rows, &[0.0; 3], LOOSE, weights(0.0, 0.25)).unwrap();
        assert!((x[1] - 2.0 / 1.25).abs() < 1e-6, "{x:?}");
        assert!(x[0].abs() < 1e-6 && x[2].abs() < 1e-6, "{x:?}");
        let x = solve_qp(3, &rows, &[0.0; 3], (-1.0, 1.0), weights(0.0, 0.25)).unwrap();
        assert!((x[1] - 1.0).abs() < 1e-6, "{x:?}");
    }

    /// Smoothness pulls neighbours together: x1 asked to 2 drags x0 and x2 with it, the more
    /// the larger the weight.
    #[test]
    fn smoothness_pulls_neighbouring_cells_together() {
        let rows = [(0, [0.0, 1.0, 0.0], -2.0)];
        let spread = |smoothness| {
            let x = solve_qp(3, &rows, &[0.0; 3], LOOSE, weights(smoothness, 0.01)).unwrap();
            assert!(
                x[0] > 0.0 && x[2] > 0.0 && (x[0] - x[2]).abs() < 1e-6,
                "{x:?}"
            );
            x[1] - x[0]
        };
        assert!(spread(1.0) < spread(0.1), "{} {}", spread(1.0), spread(0.1));
    }

    /// Turning the fold table reaches (that of a known softness per cell) is found again from
    /// the middle of the range: the QP's softness folds, by the table, to within a degree.
    #[test]
    fn assigned_softness_folds_to_the_turning_asked() {
        let model = FoldModel::builtin().unwrap();
        let (lo, hi) = model.pressure_constant_range();
        let bounds = (lo.ln(), hi.ln());
        let force = DEFAULT_MAGNET_FORCE_N;
        let dirs = [Up, Up, Up, Down, Down];
        let known: Vec<f64> = [0.2, 0.8, 0.5, 0.3, 0.9, 0.6]
            .iter()
            .map(|f| bounds.0 + f * (bounds.1 - bounds.0))
            .collect();
        let mut required = vec![0.0; known.len()];
        for (i, r) in required
            .iter_mut()
            .enumerate()
            .take(known.len() - 1)
            .skip(1)
        {
            *r = turning(model, &dirs, &known, i, force).unwrap();
        }
        let problem = SoftnessProblem {
            model,
            bounds,
            magnet_force_n: force,
            weights: weights(0.0, 0.5),
        };
        let middle = vec![0.5 * (bounds.0 + bounds.1); known.len()];
        let x = assign_softness(&problem, &dirs, &required, &middle, 12).unwrap();
        assert!(x.iter().all(|v| (bounds.0..=bounds.1).contains(v)), "{x:?}");
        for (i, asked) in required.iter().enumerate().take(known.len() - 1).skip(1) {
            let folded = turning(model, &dirs, &x, i, force).unwrap();
            assert!(
                (folded - asked).abs() < 1.0,
                "cell {i}: {folded:.2} deg against {asked:.2}"
            );
        }
    }
}
