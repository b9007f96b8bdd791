//! Floquet multipliers of a Poincaré map (Eqs. 19–24, docs/model.md §8): the two estimators of the
//! map's Jacobian J at its fixed point — the paper's least squares on section samples
//! ([`lstsq`]) and Newton shooting with a central-difference Jacobian ([`shooting`]) — and what
//! follows from J: its eigenvalues (the multipliers, [`eigenvalues`]) and the settling time,
//! both predicted from max|λ| ([`settling_from_multiplier`]) and measured on a run
//! ([`measured_settling`], the paper's 2 % criterion).
//!
//! Both estimators work on any [`PeriodicSystem`] (the planar robot, the reference oscillator,
//! later the learned gaits); [`lstsq`] only needs section samples, in any coordinates.

use crate::analysis::poincare::PeriodicSystem;
use crate::error::ModelError;
use crate::math::{self, Real};
use nalgebra::{Complex, DMatrix, DVector};

/// The paper's settling criterion: deviations below 2 % of their largest value (§IV-B).
pub const SETTLING_FRACTION: Real = 0.02;

/// Eigenvalues of a square matrix (real Schur form), sorted by decreasing modulus, a complex
/// pair with its positive imaginary part first. Fails on a non-finite matrix or if the QR
/// iteration does not converge.
pub fn eigenvalues(j: &DMatrix<Real>) -> Result<Vec<Complex<Real>>, ModelError> {
    if !j.is_square() {
        return Err(ModelError::option("jacobian", j.ncols() as Real, "must be square"));
    }
    if j.iter().any(|v| !v.is_finite()) {
        return Err(ModelError::Unsupported("the Jacobian has non-finite entries".into()));
    }
    // nalgebra's QR iteration can stall for 10⁴ iterations when a subdiagonal entry must fall
    // below ε times its neighbours (it does on some gait Jacobians that LAPACK handles):
    // retry with deflation thresholds up to 2²⁰ ε ≈ 2e-10, still far below the fits' own
    // accuracy (their residuals are 1e-3 and more).
    let b = balanced(j);
    let schur = [0, 6, 12, 20]
        .iter()
        .find_map(|&p| b.clone().try_schur(Real::EPSILON * Real::from(1u32 << p), 10_000))
        .ok_or_else(|| ModelError::Unsupported("the eigenvalue iteration did not converge".into()))?;
    let mut lambda: Vec<Complex<Real>> = schur.complex_eigenvalues().iter().copied().collect();
    lambda.sort_by(|a, b| math::modulus(*b).total_cmp(&math::modulus(*a)).then(b.im.total_cmp(&a.im)));
    Ok(lambda)
}

/// D⁻¹ J D for the diagonal D of powers of two that makes each row and column of the same
/// size (Osborne's balancing, as LAPACK's `gebal`): the same eigenvalues, computed accurately
/// also when the coordinates' units span orders of magnitude (a spatial gait's Jacobian mixes
/// centimetres and tens of radians per second, and its QR iteration need not converge unbalanced).
fn balanced(j: &DMatrix<Real>) -> DMatrix<Real> {
    let mut b = j.clone();
    let n = b.nrows();
    for _ in 0..100 {
        let mut done = true;
        for i in 0..n {
            let col: Real = (0..n).filter(|&k| k != i).map(|k| b[(k, i)].abs()).sum();
            let row: Real = (0..n).filter(|&k| k != i).map(|k| b[(i, k)].abs()).sum();
            if col == 0.0 || row == 0.0 {
                continue;
            }
            let mut f = 1.0;
            while col * f < row / (2.0 * f) {
                f *= 2.0;
            }
            while col * f > 2.0 * row / f {
                f /= 2.0;
            }
            if (col * f + row / f) < 0.95 * (col + row) {
                done = false;
                b.column_mut(i).scale_mut(f);
                b.row_mut(i).unscale_mut(f);
            }
        }
        if done {
            break;
        }
    }
    b
}

/// Largest modulus of the multipliers (NaN if there are none).
pub fn max_abs(lambda: &[Complex<Real>]) -> Real {
    lambda.iter().map(|l| math::modulus(*l)).reduce(Real::max).unwrap_or(Real::NAN)
}

/// Settling time predicted by the slowest multiplier: deviations shrink by max|λ| per period,
/// so they fall to 2 % after T ln 0.02 / ln max|λ| (docs/model.md §8). `None` unless 0 ≤ max|λ| < 1.
pub fn settling_from_multiplier(max_abs: Real, period: Real) -> Option<Real> {
    if !(max_abs.is_finite() && (0.0..1.0).contains(&max_abs)) {
        return None;
    }
    Some(period * math::ln(SETTLING_FRACTION) / math::ln(max_abs))
}

/// Settling time measured on section samples `samples[i]` (taken at t = i T) around the fixed
/// point: with ΔX_i = X_i − X_f scaled per component by its largest |ΔX| over the run (the
/// paper's ΔX_i / max ΔX_i), the run is settled from the first sample after which every scaled
/// component stays below 2 %. Components whose largest deviation is below `floor` (same
/// units, e.g. 1e-9 of the system's scale) are left out as numerically constant. `None` if the
/// last three samples are not all settled (the run is still moving or never converges), or if
/// there are fewer than four samples.
pub fn measured_settling(
    samples: &[Vec<Real>],
    fixed_point: &[Real],
    floor: &[Real],
    period: Real,
) -> Option<Real> {
    let n = samples.len();
    let d = fixed_point.len();
    if n < 4 || floor.len() != d {
        return None;
    }
    let dev = |s: &Vec<Real>, c: usize| (s[c] - fixed_point[c]).abs();
    let scale: Vec<Real> = (0..d).map(|c| samples.iter().map(|s| dev(s, c)).fold(0.0, Real::max)).collect();
    let err = |s: &Vec<Real>| {
        (0..d).filter(|&c| scale[c] > floor[c]).map(|c| dev(s, c) / scale[c]).fold(0.0, Real::max)
    };
    if !samples.iter().all(|s| s.iter().all(|v| v.is_finite())) {
        return None;
    }
    if samples[n - 3..].iter().any(|s| err(s) >= SETTLING_FRACTION) {
        return None;
    }
    let last_bad = samples.iter().rposition(|s| err(s) >= SETTLING_FRACTION);
    Some(last_bad.map_or(0, |i| i + 1) as Real * period)
}

/// The least-squares estimate of J (Eqs. 20–23).
#[derive(Debug, Clone, PartialEq)]
pub struct LstsqFit {
    /// J, the Jacobian of the map in the samples' coordinates.
    pub jacobian: DMatrix<Real>,
    /// The offset b = X_f − J X_f of X_{i+1} ≈ J X_i + b (the paper's B = bᵀ).
    pub offset: DVector<Real>,
    /// The fixed point X_f = (I − J)⁻¹ b (NaN if I − J is singular).
    pub fixed_point: DVector<Real>,
    /// Eigenvalues of J, by decreasing modulus.
    pub multipliers: Vec<Complex<Real>>,
    /// Condition number s_max / s_min of the centred, scaled regressor (∞ if rank deficient).
    pub condition: Real,
    /// Singular values kept (those above `rcond` s_max): the rank used.
    pub rank: usize,
    /// Number of sample pairs (X_i, X_{i+1}) fitted.
    pub pairs: usize,
    /// Relative residual ‖Y₂ − Ŷ₂‖ / ‖Y₂ − mean‖ (Frobenius) of the fit.
    pub relative_residual: Real,
}

/// Relative RMS variation below which [`lstsq`] treats a column as constant: the rounding of a
/// constant column's centring (a few ulps) must not be scaled up into a direction of its own.
pub const CONSTANT_RMS: Real = 1e-12;

/// The paper's least squares (Eqs. 20–23) on section samples: each run in `runs` is a sequence
/// of consecutive sections X_1 … X_{n+1} (one long transient run, or several short runs from
/// perturbations of the fixed point), and every consecutive pair (X_i, X_{i+1}) enters
/// Y₂ = Y₁ Jᵀ + 1 B.
///
/// Solved as the paper's [Y₁ 1] regression but better conditioned: the columns of Y₁ and Y₂ are
/// centred (which eliminates B: B = m₂ − m₁ Jᵀ from the column means m) and those of Y₁ scaled
/// to unit RMS, then the system is solved by SVD, singular values below `rcond` s_max being
/// treated as zero (a minimum-norm solution, so an unexcited direction — such as y_i − y at a
/// stroboscopic section — gets a zero multiplier instead of noise). A column that never varies
/// (to [`CONSTANT_RMS`] of its mean) is zeroed (its singular value is 0).
pub fn lstsq(runs: &[Vec<Vec<Real>>], rcond: Real) -> Result<LstsqFit, ModelError> {
    let d = runs.iter().flat_map(|r| r.first()).map(|x| x.len()).next().unwrap_or(0);
    if d == 0 {
        return Err(ModelError::option("samples", 0.0, "need section samples"));
    }
    if runs.iter().flatten().any(|x| x.len() != d || x.iter().any(|v| !v.is_finite())) {
        return Err(ModelError::option("samples", d as Real, "samples must be finite and of one dimension"));
    }
    if !(rcond.is_finite() && (0.0..1.0).contains(&rcond)) {
        return Err(ModelError::option("rcond", rcond, "must be in [0, 1)"));
    }
    let pairs: Vec<(&Vec<Real>, &Vec<Real>)> =
        runs.iter().flat_map(|r| r.iter().zip(r.iter().skip(1))).collect();
    let n = pairs.len();
    if n < d + 1 {
        return Err(ModelError::option(
            "samples",
            n as Real,
            &format!("need at least {} sample pairs", d + 1),
        ));
    }
    let y1 = DMatrix::from_fn(n, d, |i, c| pairs[i].0[c]);
    let y2 = DMatrix::from_fn(n, d, |i, c| pairs[i].1[c]);
    let m1 = DVector::from_fn(d, |c, _| y1.column(c).mean());
    let m2 = DVector::from_fn(d, |c, _| y2.column(c).mean());
    let mut k = y1.clone();
    let mut y2c = y2.clone();
    let mut s = DVector::from_element(d, 1.0);
    for c in 0..d {
        k.column_mut(c).add_scalar_mut(-m1[c]);
        y2c.column_mut(c).add_scalar_mut(-m2[c]);
        let rms = k.column(c).norm() / (n as Real).sqrt();
        if rms > CONSTANT_RMS * m1[c].abs() {
            s[c] = rms;
            k.column_mut(c).unscale_mut(rms);
        } else {
            // A constant column (its centring leaves rounding only): no variation to fit.
            k.column_mut(c).fill(0.0);
        }
    }
    let svd = k.clone().svd(true, true);
    let sv = &svd.singular_values;
    let s_max = sv.max();
    let s_min = sv.min();
    let condition = if s_min > 0.0 { s_max / s_min } else { Real::INFINITY };
    let eps = rcond * s_max;
    let rank = sv.iter().filter(|&&v| v > eps).count();
    let w = svd.solve(&y2c, eps).map_err(|e| ModelError::Unsupported(format!("least squares: {e}")))?;
    // Y₂c ≈ K W with K = Y₁c diag(1/s), so Jᵀ = diag(1/s) W.
    let jt = DMatrix::from_fn(d, d, |r, c| w[(r, c)] / s[r]);
    let jacobian = jt.transpose();
    let offset = &m2 - &jacobian * &m1;
    let fixed_point = (DMatrix::identity(d, d) - &jacobian)
        .lu()
        .solve(&offset)
        .unwrap_or_else(|| DVector::from_element(d, Real::NAN));
    let resid = &y2c - &k * &w;
    let relative_residual = resid.norm() / y2c.norm().max(Real::MIN_POSITIVE);
    let multipliers = eigenvalues(&jacobian)?;
    Ok(LstsqFit { jacobian, offset, fixed_point, multipliers, condition, rank, pairs: n, relative_residual })
}

/// Central-difference Jacobian of the one-period map at `z`: column j is
/// (P(z + h_j e_j) − P(z − h_j e_j)) / 2h_j with h_j = `rel_step` × scale_j. Both runs use the
/// system's own fixed step, so the difference carries no step-size noise.
pub fn map_jacobian<S: PeriodicSystem + ?Sized>(
    system: &S,
    z: &[Real],
    rel_step: Real,
) -> Result<DMatrix<Real>, ModelError> {
    let scale = system.scale();
    let d = z.len();
    let mut j = DMatrix::zeros(d, d);
    for c in 0..d {
        let h = rel_step * scale[c];
        let mut zp = z.to_vec();
        let mut zm = z.to_vec();
        zp[c] += h;
        zm[c] -= h;
        let (pp, pm) = (system.map(&zp)?, system.map(&zm)?);
        for r in 0..d {
            j[(r, c)] = (pp[r] - pm[r]) / (2.0 * h);
        }
    }
    Ok(j)
}

/// Options of [`shooting`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShootingOptions {
    /// Central-difference step, relative to each component's scale (default 1e-5).
    pub fd_step: Real,
    /// Newton stops when max_c |P(z) − z|_c / scale_c ≤ this (default 1e-9).
    pub tol: Real,
    /// Newton iterations at most (default 20).
    pub max_iter: usize,
    /// Largest Newton step, in scale units (max norm); longer steps are shortened (default 1).
    pub max_step: Real,
    /// Also compute J with the difference step times this factor and report how much it moves
    /// ([`ShootingFit::fd_sensitivity`]); `None` skips the check (default `Some(10.0)`).
    pub check_factor: Option<Real>,
}

impl Default for ShootingOptions {
    fn default() -> Self {
        Self { fd_step: 1e-5, tol: 1e-9, max_iter: 20, max_step: 1.0, check_factor: Some(10.0) }
    }
}

/// The result of Newton shooting on P(z) − z = 0.
#[derive(Debug, Clone, PartialEq)]
pub struct ShootingFit {
    /// Whether the residual fell below the tolerance.
    pub converged: bool,
    /// The last iterate: the fixed point z* if converged.
    pub fixed_point: Vec<Real>,
    /// Jacobian of P at the last iterate (central differences).
    pub jacobian: DMatrix<Real>,
    /// Its eigenvalues, by decreasing modulus.
    pub multipliers: Vec<Complex<Real>>,
    /// Newton iterations taken.
    pub iterations: usize,
    /// Final scaled residual max_c |P(z) − z|_c / scale_c.
    pub residual: Real,
    /// With the check on: max |Ĵ(h) − Ĵ(f h)| / max |Ĵ(h)| in scaled coordinates
    /// (Ĵ = D⁻¹ J D), f the check factor — small when J does not depend on the step.
    pub fd_sensitivity: Option<Real>,
    /// With the check on: |max|λ(h)| − max|λ(f h)||.
    pub fd_max_abs_change: Option<Real>,
}

fn scaled_residual(pz: &[Real], z: &[Real], scale: &[Real]) -> Real {
    pz.iter().zip(z).zip(scale).map(|((p, z), s)| ((p - z) / s).abs()).fold(0.0, Real::max)
}

/// Newton shooting for the fixed point of the one-period map from `z0` (typically the state
/// after a transient), then the central-difference Jacobian there (docs/model.md §8 (b)).
///
/// Each Newton step solves (J − I) δ = z − P(z) with J from [`map_jacobian`], is shortened to
/// at most `max_step` scale units, and is halved (up to 10 times) until the residual falls; a
/// trial that blows up counts as not falling. Returns `converged: false` (not an error) when no
/// fixed point is found; errors only for a system that cannot be shot or a start that fails.
pub fn shooting<S: PeriodicSystem + ?Sized>(
    system: &S,
    z0: &[Real],
    options: &ShootingOptions,
) -> Result<ShootingFit, ModelError> {
    let o = options;
    if !system.smooth_map() {
        return Err(ModelError::Unsupported(
            "Newton shooting needs a smooth one-period map (for the planar robot: regularized friction)"
                .into(),
        ));
    }
    if !(o.fd_step.is_finite() && o.fd_step > 0.0) {
        return Err(ModelError::option("fd_step", o.fd_step, "must be finite and > 0"));
    }
    if !(o.tol.is_finite() && o.tol > 0.0) {
        return Err(ModelError::option("tol", o.tol, "must be finite and > 0"));
    }
    if !(o.max_step.is_finite() && o.max_step > 0.0) {
        return Err(ModelError::option("max_step", o.max_step, "must be finite and > 0"));
    }
    if let Some(f) = o.check_factor {
        if !(f.is_finite() && f > 0.0 && f != 1.0) {
            return Err(ModelError::option("check_factor", f, "must be finite, > 0 and not 1"));
        }
    }
    let scale = system.scale();
    let d = system.dim();
    if z0.len() != d {
        return Err(ModelError::option("z0", z0.len() as Real, "must have the system's dimension"));
    }
    let mut z = z0.to_vec();
    let mut pz = system.map(&z)?;
    let mut residual = scaled_residual(&pz, &z, &scale);
    let mut iterations = 0;
    while residual > o.tol && iterations < o.max_iter {
        let j = match map_jacobian(system, &z, o.fd_step) {
            Ok(j) => j,
            Err(ModelError::Diverged { .. }) => break,
            Err(e) => return Err(e),
        };
        // Scaled coordinates: (Ĵ − I) δ̂ = −r̂ with Ĵ = D⁻¹ J D.
        let a =
            DMatrix::from_fn(d, d, |r, c| j[(r, c)] * scale[c] / scale[r] - if r == c { 1.0 } else { 0.0 });
        let rhs = DVector::from_fn(d, |r, _| (z[r] - pz[r]) / scale[r]);
        let Some(mut step) = a.lu().solve(&rhs) else { break };
        let len = step.amax();
        if !len.is_finite() {
            break;
        }
        if len > o.max_step {
            step *= o.max_step / len;
        }
        let mut alpha = 1.0;
        let mut accepted = false;
        for _ in 0..=10 {
            let trial: Vec<Real> = (0..d).map(|c| z[c] + alpha * step[c] * scale[c]).collect();
            if let Ok(p) = system.map(&trial) {
                let r = scaled_residual(&p, &trial, &scale);
                if r < residual {
                    (z, pz, residual, accepted) = (trial, p, r, true);
                    break;
                }
            }
            alpha *= 0.5;
        }
        iterations += 1;
        if !accepted {
            break;
        }
    }
    let converged = residual <= o.tol;
    let jacobian = map_jacobian(system, &z, o.fd_step)?;
    let multipliers = eigenvalues(&jacobian)?;
    let (mut fd_sensitivity, mut fd_max_abs_change) = (None, None);
    if let Some(f) = o.check_factor {
        let other = map_jacobian(system, &z, o.fd_step * f)?;
        let scaled = |m: &DMatrix<Real>| DMatrix::from_fn(d, d, |r, c| m[(r, c)] * scale[c] / scale[r]);
        let (a, b) = (scaled(&jacobian), scaled(&other));
        fd_sensitivity = Some((&a - &b).amax() / a.amax().max(Real::MIN_POSITIVE));
        fd_max_abs_change = Some((max_abs(&multipliers) - max_abs(&eigenvalues(&other)?)).abs());
    }
    Ok(ShootingFit {
        converged,
        fixed_point: z,
        jacobian,
        multipliers,
        iterations,
        residual,
        fd_sensitivity,
        fd_max_abs_change,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Balancing leaves the spectrum alone and rescues a badly scaled matrix: a rotation by
    /// 0.3 rad scaled by 0.9, conjugated by diag(1e-4, 1, 1e4) and padded with a decoupled 0.5.
    #[test]
    fn eigenvalues_of_a_badly_scaled_matrix() {
        let (c, s) = (0.9 * math::cos(0.3), 0.9 * math::sin(0.3));
        let a = DMatrix::from_row_slice(3, 3, &[c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 0.5]);
        let d = DMatrix::from_diagonal(&DVector::from_row_slice(&[1e-4, 1.0, 1e4]));
        let d_inv = DMatrix::from_diagonal(&DVector::from_row_slice(&[1e4, 1.0, 1e-4]));
        let j = &d * &a * &d_inv;
        let l = eigenvalues(&j).unwrap();
        assert!(
            (math::modulus(l[0]) - 0.9).abs() < 1e-12 && (l[0].im - 0.9 * math::sin(0.3)).abs() < 1e-12,
            "{l:?}"
        );
        assert!((l[2].re - 0.5).abs() < 1e-12);
    }

    /// A 25-dimensional gait Jacobian (the held-command least squares of a 12 Hz gait that
    /// tips the robot over, rows of `testdata/stalled_schur.txt`, already balanced) on which
    /// nalgebra's QR iteration stalls at deflation thresholds up to 2¹² ε: the retry finds
    /// LAPACK's (NumPy's) spectrum.
    #[test]
    fn eigenvalues_when_the_qr_iteration_stalls_at_epsilon() {
        let rows: Vec<Real> = include_str!("testdata/stalled_schur.txt")
            .split_whitespace()
            .map(|v| v.parse().unwrap())
            .collect();
        let j = DMatrix::from_row_slice(25, 25, &rows);
        assert!(j.clone().try_schur(4096.0 * Real::EPSILON, 10_000).is_none(), "the case must stall");
        let l = eigenvalues(&j).unwrap();
        let numpy = [1.321103699559, 1.151844500423, 1.001806095280];
        for (got, want) in l.iter().zip(numpy) {
            assert!((math::modulus(*got) - want).abs() < 1e-9, "{l:?}");
        }
    }

    #[test]
    fn eigenvalues_of_a_rotation_scaled_by_half() {
        let (c, s) = (0.5 * math::cos(0.3), 0.5 * math::sin(0.3));
        let j = DMatrix::from_row_slice(3, 3, &[c, -s, 0.0, s, c, 0.0, 0.0, 0.0, -0.1]);
        let l = eigenvalues(&j).unwrap();
        assert!(math::modulus(l[0] - Complex::new(c, s)) < 1e-14, "{l:?}");
        assert!(math::modulus(l[1] - Complex::new(c, -s)) < 1e-14);
        assert!(math::modulus(l[2] - Complex::new(-0.1, 0.0)) < 1e-14);
        assert!((max_abs(&l) - 0.5).abs() < 1e-14);
    }

    #[test]
    fn predicted_settling_follows_the_log_rule() {
        // 0.5^k < 0.02 from k = log(0.02)/log(0.5) = 5.64 periods.
        let t = settling_from_multiplier(0.5, 0.2).unwrap();
        assert!((t - 0.2 * 5.643_856_189_774_724).abs() < 1e-12);
        assert_eq!(settling_from_multiplier(1.2, 0.2), None);
        assert_eq!(settling_from_multiplier(Real::NAN, 0.2), None);
    }

    #[test]
    fn measured_settling_uses_the_two_percent_rule() {
        // Deviation 0.5^i: below 2 % of the first from i = 6.
        let s: Vec<Vec<Real>> = (0..30).map(|i| vec![1.0 + math::powi(0.5, i), 2.0]).collect();
        assert_eq!(measured_settling(&s, &[1.0, 2.0], &[1e-12, 1e-12], 0.1), Some(0.6000000000000001));
        let s: Vec<Vec<Real>> = (0..30).map(|i| vec![if i % 2 == 0 { 1.0 } else { -1.0 }]).collect();
        assert_eq!(measured_settling(&s, &[0.0], &[1e-12], 0.1), None);
    }

    /// An exactly linear map X' = A X + b is recovered exactly, rank deficiency included.
    #[test]
    fn lstsq_recovers_an_affine_map() {
        let a = DMatrix::from_row_slice(2, 2, &[0.5, 0.2, -0.1, 0.3]);
        let b = DVector::from_row_slice(&[1.0, -2.0]);
        let mut x = DVector::from_row_slice(&[3.0, 1.0]);
        let run: Vec<Vec<Real>> = (0..12)
            .map(|_| {
                let v = x.as_slice().to_vec();
                x = &a * &x + &b;
                v
            })
            .collect();
        let fit = lstsq(std::slice::from_ref(&run), 1e-12).unwrap();
        assert!((&fit.jacobian - &a).amax() < 1e-9, "{}", fit.jacobian);
        let xf = (DMatrix::identity(2, 2) - &a).lu().solve(&b).unwrap();
        assert!((&fit.fixed_point - xf).amax() < 1e-9);
        assert_eq!(fit.rank, 2);
        // A duplicated coordinate (offset by a constant) is a zero-multiplier direction.
        let dup: Vec<Vec<Real>> = run.iter().map(|v| vec![v[0], v[1], v[0] + 5.0]).collect();
        let fit = lstsq(&[dup], 1e-9).unwrap();
        assert_eq!(fit.rank, 2);
        assert!(fit.condition > 1e8);
        assert!(math::modulus(fit.multipliers[2]) < 1e-9, "{:?}", fit.multipliers);
        // A constant coordinate whose mean does not round back to it (0.1, 300 times) is
        // no direction: before the constant test its rounding residue was scaled to unit RMS
        // and fitted as a multiplier of exactly 1.
        let long: Vec<Vec<Real>> =
            (0..300).map(|i| vec![math::sin(0.3 * i as Real), math::cos(0.7 * i as Real), 0.1]).collect();
        let m1: Real = long.iter().map(|v| v[2]).sum::<Real>() / 300.0;
        assert_ne!(m1, long[0][2], "the case needs a mean with rounding");
        let fit = lstsq(&[long], 1e-9).unwrap();
        assert_eq!(fit.rank, 2);
        assert!(
            fit.multipliers.iter().all(|m| (math::modulus(*m) - 1.0).abs() > 1e-6),
            "{:?}",
            fit.multipliers
        );
    }

    #[test]
    fn lstsq_needs_enough_pairs() {
        let run = vec![vec![1.0, 2.0], vec![1.5, 2.5]];
        assert!(
            matches!(lstsq(&[run], 1e-9), Err(ModelError::InvalidOption { name, .. }) if name == "samples")
        );
    }
}
