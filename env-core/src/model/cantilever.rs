//! The large-deflection cantilever of Fig. 10 (docs/model.md §6): a planar elastica clamped at one end,
//! free at the other, under a uniform distributed load w (N/m) that is either a **follower**
//! load (normal to the deformed beam, like the hydrodynamic pressure D of Eq. 14 times the pad
//! width) or a **dead** load (fixed direction, perpendicular to the undeformed beam).
//!
//! Equations (s = arc length from the clamp, θ the tangent angle, G(s) = ∫ₛᴸ q ds' the load
//! carried beyond s): EI θ″ = −t(θ) × G, G′ = −q, r′ = t(θ), with θ′(L) = 0, G(L) = 0 at the free
//! tip. They are integrated from the tip toward the clamp. For the follower load the solution is
//! invariant under rotation, so the tip angle is set to 0 and the shape rotated afterwards so that
//! the clamp angle is 0 — no shooting (docs/model.md §6). The dead load needs the tip angle that makes
//! the clamp angle 0: found by bisection.

use crate::error::ModelError;
use crate::math::{self, cross, dir, Real, Vec2};

/// How the distributed load is directed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Load {
    /// Normal to the deformed beam (pressure).
    Follower,
    /// Fixed direction, perpendicular to the undeformed beam.
    Dead,
}

impl std::str::FromStr for Load {
    type Err = ModelError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "follower" => Ok(Load::Follower),
            "dead" => Ok(Load::Dead),
            other => Err(ModelError::option_text("load", other, "expected `follower` or `dead`")),
        }
    }
}

/// Integration steps along the beam (RK4; the shape converges to ~1e-10 at this count).
const STEPS: usize = 2000;

/// Shape of the cantilever at the given tip angle: returns (clamp angle, clamp position) with
/// the tip at the origin, integrating from the tip. `q` = w L³/EI is the only parameter in
/// nondimensional form (L = 1, EI = 1).
fn integrate_from_tip(q: Real, load: Load, tip_angle: Real) -> (Real, Vec2) {
    // State: θ, κ = θ', G (2), r (2), as functions of σ = 1 − s (from the tip).
    let ds = 1.0 / STEPS as Real;
    let load_at = |theta: Real| -> Vec2 {
        match load {
            // Pressure pushing on the beam's lower face: along its upward normal.
            Load::Follower => Vec2::new(-math::sin(theta), math::cos(theta)) * q,
            Load::Dead => Vec2::new(0.0, q),
        }
    };
    let f = |y: &[Real; 6]| -> [Real; 6] {
        let t = dir(y[0]);
        let g = Vec2::new(y[2], y[3]);
        let qv = load_at(y[0]);
        // d/dσ = −d/ds: θ' → −κ, κ' → +t×G, G' → +q, r' → −t.
        [-y[1], cross(t, g), qv.x, qv.y, -t.x, -t.y]
    };
    let mut y = [tip_angle, 0.0, 0.0, 0.0, 0.0, 0.0];
    for _ in 0..STEPS {
        let add =
            |a: &[Real; 6], k: &[Real; 6], h: Real| -> [Real; 6] { std::array::from_fn(|i| a[i] + h * k[i]) };
        let k1 = f(&y);
        let k2 = f(&add(&y, &k1, 0.5 * ds));
        let k3 = f(&add(&y, &k2, 0.5 * ds));
        let k4 = f(&add(&y, &k3, ds));
        y = std::array::from_fn(|i| y[i] + ds / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]));
    }
    (y[0], Vec2::new(y[4], y[5]))
}

/// Deformed shape of the cantilever: (tip position relative to the clamp, in the clamp frame
/// whose x axis is the clamp tangent), for the nondimensional load `q` = w L³/EI and L = 1.
pub fn tip_position(q: Real, load: Load) -> Vec2 {
    let (clamp_angle, clamp) = match load {
        Load::Follower => integrate_from_tip(q, load, 0.0),
        Load::Dead => {
            // The clamp angle rises with the tip angle (clamp = tip − total bend); bisect on
            // [0, π/2] for the tip angle that puts the clamp at 0.
            let (mut lo, mut hi) = (0.0, std::f64::consts::FRAC_PI_2);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                let (c, _) = integrate_from_tip(q, load, mid);
                if c > 0.0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            integrate_from_tip(q, load, 0.5 * (lo + hi))
        }
    };
    // Tip relative to the clamp, rotated into the clamp frame.
    let rel = -clamp;
    let (s, c) = math::sin_cos(-clamp_angle);
    Vec2::new(c * rel.x - s * rel.y, s * rel.x + c * rel.y)
}

/// Projected length ratio l_d / l0 = (r(L) − r(0))·t(0) / L of a cantilever of length
/// `length` (m), width `width` (m) and rigidity `ei` (N m²) under a uniform pressure
/// `pressure_pa` (Pa) (load w = pressure × width) (Fig. 3a, Fig. 10). Can be negative for a
/// beam curled past its clamp.
pub fn projected_length_ratio(
    ei: Real,
    pressure_pa: Real,
    length: Real,
    width: Real,
    load: Load,
) -> Result<Real, ModelError> {
    let check = |name: &str, v: Real, zero_ok: bool| {
        if v.is_finite() && (v > 0.0 || (zero_ok && v == 0.0)) {
            Ok(())
        } else {
            Err(ModelError::option(
                name,
                v,
                if zero_ok { "must be finite and >= 0" } else { "must be finite and > 0" },
            ))
        }
    };
    check("ei", ei, false)?;
    check("pressure_pa", pressure_pa, true)?;
    check("length", length, false)?;
    check("width", width, false)?;
    let q = pressure_pa * width * math::powi(length, 3) / ei;
    Ok(tip_position(q, load).x)
}

/// The follower load q = w L³/EI at which the tip first comes back over the clamp (l_d = 0),
/// ≈ 14.33 (docs/model.md §6); found once by bisection.
pub fn fold_back_load() -> Real {
    static Q: std::sync::OnceLock<Real> = std::sync::OnceLock::new();
    *Q.get_or_init(|| {
        let (mut lo, mut hi) = (10.0, 20.0);
        for _ in 0..50 {
            let mid = 0.5 * (lo + hi);
            if tip_position(mid, Load::Follower).x > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    })
}

/// The projected length ratio that carries lift, in [0, 1]: l_d/l0 clipped, and 0 for every
/// follower load beyond [`fold_back_load`] — a beam that has folded back past its clamp keeps no
/// lifting area even where, wound further into a spiral, its tip projects forward again (the
/// paper sets the reduction to 100 % there).
pub fn lifting_length_ratio(
    ei: Real,
    pressure_pa: Real,
    length: Real,
    width: Real,
) -> Result<Real, ModelError> {
    let ratio = projected_length_ratio(ei, pressure_pa, length, width, Load::Follower)?;
    let q = pressure_pa * width * math::powi(length, 3) / ei;
    Ok(if q >= fold_back_load() { 0.0 } else { ratio.clamp(0.0, 1.0) })
}

/// Lift reduction 100 (1 − l_d/l0) in %, clipped to [0, 100] (Fig. 10): from
/// [`lifting_length_ratio`] for a follower load (100 % once folded back), from the clipped
/// projected length for a dead load (which never folds back).
pub fn lift_reduction_percent(
    ei: Real,
    pressure_pa: Real,
    length: Real,
    width: Real,
    load: Load,
) -> Result<Real, ModelError> {
    let ratio = match load {
        Load::Follower => lifting_length_ratio(ei, pressure_pa, length, width)?,
        Load::Dead => projected_length_ratio(ei, pressure_pa, length, width, load)?.clamp(0.0, 1.0),
    };
    Ok((100.0 * (1.0 - ratio)).clamp(0.0, 100.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn follower_load_matches_model_md_checkpoints() {
        for &(q, ratio, tol) in &[
            (1.0, 0.991, 0.002),
            (3.0, 0.922, 0.003),
            (7.0, 0.630, 0.005),
            (10.0, 0.355, 0.005),
            (14.33, 0.0, 0.01),
        ] {
            let got = tip_position(q, Load::Follower).x;
            assert!((got - ratio).abs() < tol, "q {q}: {got} vs {ratio}");
        }
    }

    #[test]
    fn small_loads_match_linear_beam_theory() {
        // Tip deflection w L⁴ / 8 EI, i.e. q / 8 in units of L; both loads agree at small q.
        for load in [Load::Follower, Load::Dead] {
            let q = 1e-3;
            let tip = tip_position(q, load);
            assert!((tip.y - q / 8.0).abs() / (q / 8.0) < 1e-3, "{load:?}: {}", tip.y);
        }
    }

    #[test]
    fn dead_load_never_folds_back() {
        let mut prev = 1.0;
        for q in [1.0, 10.0, 100.0, 1e3, 1e4] {
            let r = tip_position(q, Load::Dead).x;
            assert!(r > 0.0 && r < prev, "q {q}: {r}");
            prev = r;
        }
    }

    #[test]
    fn a_beam_folded_past_its_clamp_lifts_nothing_however_far_it_curls() {
        let q0 = fold_back_load();
        assert!((q0 - 14.33).abs() < 0.02, "{q0}");
        // Far beyond, the spiral's tip projects forward again, but it carries no lift.
        assert!(tip_position(200.0, Load::Follower).x > 0.0);
        let ratio =
            |q: Real| lifting_length_ratio(1.0, q / (0.04 * math::powi(0.04, 3)), 0.04, 0.04).unwrap();
        assert_eq!(ratio(200.0), 0.0);
        assert_eq!(ratio(q0 + 0.01), 0.0);
        assert!((ratio(1.0) - 0.991).abs() < 0.002);
    }

    #[test]
    fn bad_inputs_name_themselves() {
        assert!(matches!(projected_length_ratio(0.0, 1.0, 0.04, 0.04, Load::Follower),
            Err(ModelError::InvalidOption { name, .. }) if name == "ei"));
        assert!(matches!(projected_length_ratio(1e-3, -1.0, 0.04, 0.04, Load::Follower),
            Err(ModelError::InvalidOption { name, .. }) if name == "pressure_pa"));
        assert!((projected_length_ratio(1e-3, 0.0, 0.04, 0.04, Load::Follower).unwrap() - 1.0).abs() < 1e-12);
    }
}
