//! A periodically forced linear damped oscillator ẍ + c ẋ + k x = F cos(2π f t) has known
//! multipliers — the eigenvalues of e^{A T}, A = [[0, 1], [−k, −c]], i.e. e^{μT} with
//! μ = −c/2 ± i √(k − c²/4) — and a known fixed point, the forced response at t = 0. Shooting
//! must match them to 1e-6; the least squares on perturbed samples to 1e-3 (on the transient
//! too, since the map is exactly affine).

use env_core::math::{self, Complex};
use env_core::prelude::*;
use std::f64::consts::PI;

const C: f64 = 0.2;
const K: f64 = 4.0;
const F: f64 = 1.0;
const FREQ: f64 = 0.5;

fn oscillator() -> ForcedOscillator {
    ForcedOscillator {
        damping: C,
        stiffness: K,
        cubic: 0.0,
        force: F,
        freq_hz: FREQ,
        ..ForcedOscillator::default()
    }
}

/// e^{μT} for both roots, the one with positive imaginary part first.
fn exact_multipliers() -> [Complex; 2] {
    let t = 1.0 / FREQ;
    let (re, im) = (-C / 2.0, (K - C * C / 4.0).sqrt());
    let m = math::exp(re * t);
    let (c, s) = (m * math::cos(im * t), (m * math::sin(im * t)).abs());
    [Complex::new(c, s), Complex::new(c, -s)]
}

/// x(0), ẋ(0) of the forced response x = Re(F e^{iωt} / (k − ω² + i c ω)).
fn exact_fixed_point() -> [f64; 2] {
    let w = 2.0 * PI * FREQ;
    let h = Complex::new(F, 0.0) / Complex::new(K - w * w, C * w);
    [h.re, -w * h.im]
}

fn assert_close(got: &[Complex], tol: f64) {
    let want = exact_multipliers();
    assert_eq!(got.len(), 2);
    for (g, w) in got.iter().zip(&want) {
        assert!(math::modulus(g - w) < tol, "multipliers {got:?}, expected {want:?}");
    }
}

#[test]
fn shooting_matches_the_exact_multipliers_and_fixed_point() {
    let a = analyse(&oscillator(), &FloquetOptions::default()).unwrap();
    assert_eq!(a.classification, Classification::StableLimitCycle);
    assert_close(&a.multipliers, 1e-6);
    let z = a.fixed_point.unwrap();
    let want = exact_fixed_point();
    assert!((z[0] - want[0]).abs() < 1e-6 && (z[1] - want[1]).abs() < 1e-6, "{z:?} vs {want:?}");
    assert!(a.fd_sensitivity.unwrap() < 1e-6, "a linear map's differences do not depend on the step");
    // Deviations shrink by |λ| = e^{−cT/2} per period.
    let predicted = a.settling_time_s.unwrap();
    assert!((predicted - 2.0 * math::ln(0.02) / math::ln(math::exp(-C))).abs() < 1e-6);
}

#[test]
fn least_squares_on_perturbed_samples_matches_to_1e_3() {
    let o =
        FloquetOptions { method: Method::Lstsq, samples: Samples::Perturbed, ..FloquetOptions::default() };
    let a = analyse(&oscillator(), &o).unwrap();
    assert_eq!(a.classification, Classification::StableLimitCycle);
    assert_close(&a.multipliers, 1e-3);
    let z = a.fixed_point.unwrap();
    let want = exact_fixed_point();
    assert!((z[0] - want[0]).abs() < 1e-3 && (z[1] - want[1]).abs() < 1e-3);
    assert!(a.condition.unwrap() < 10.0, "random perturbations excite both directions evenly");
}

#[test]
fn least_squares_on_the_transient_matches_too() {
    let o =
        FloquetOptions { method: Method::Lstsq, samples: Samples::Transient, ..FloquetOptions::default() };
    let a = analyse(&oscillator(), &o).unwrap();
    assert_close(&a.multipliers, 1e-3);
}

/// The shooting's Jacobian is the one-period map's, which the least squares recovers from raw
/// samples of the system's own orbit: the two must agree whatever the samples.
#[test]
fn the_two_estimators_agree_on_a_hand_made_sample_set() {
    let osc = oscillator();
    let runs: Vec<Vec<Vec<f64>>> =
        [[0.3, -0.2], [-0.5, 0.1], [0.1, 0.4]].iter().map(|z0| osc.orbit(z0, 3).unwrap()).collect();
    let fit = lstsq(&runs, 1e-12).unwrap();
    let shot = shooting(&osc, &[0.0, 0.0], &ShootingOptions::default()).unwrap();
    assert!(shot.converged && shot.iterations <= 2, "Newton is exact on a linear map");
    assert!((&fit.jacobian - &shot.jacobian).amax() < 1e-8);
}
