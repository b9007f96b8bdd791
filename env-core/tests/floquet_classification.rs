//! The classes of a run on systems whose behaviour is known: a forced oscillator with negative
//! damping has an unstable periodic orbit (|λ| = e^{|c|T/2} > 1) that the run leaves; the
//! forced Duffing oscillator ẍ + 0.3 ẋ − x + x³ = γ cos 1.2t goes through the textbook
//! sequence period 1 (γ = 0.20), period 2 (0.28), period 4 (0.29) to chaos (0.50); a run that
//! blows up is diverged.

use env_core::math;
use env_core::prelude::*;
use std::f64::consts::TAU;

fn duffing(gamma: f64) -> ForcedOscillator {
    ForcedOscillator {
        damping: 0.3,
        stiffness: -1.0,
        cubic: 1.0,
        force: gamma,
        freq_hz: 1.2 / TAU,
        steps_per_period: 500,
        z0: [1.0, 0.0],
    }
}

fn long() -> FloquetOptions {
    FloquetOptions { transient_periods: 200, ..FloquetOptions::default() }
}

#[test]
fn negative_damping_is_unstable_periodic() {
    let osc = ForcedOscillator { damping: -0.3, ..ForcedOscillator::default() };
    let want = math::exp(0.3f64 / 2.0 * 2.0); // e^{|c| T / 2}, T = 2 s
    for method in [Method::Shooting, Method::Lstsq] {
        let a = analyse(&osc, &FloquetOptions { method, ..FloquetOptions::default() }).unwrap();
        assert_eq!(a.classification, Classification::UnstablePeriodic, "{method:?}");
        assert!(a.max_abs > 1.0 && (a.max_abs - want).abs() < 1e-3, "{method:?}: {}", a.max_abs);
        assert_eq!(a.settling_time_s, None);
    }
}

#[test]
fn duffing_period_one_is_a_stable_limit_cycle() {
    let a = analyse(&duffing(0.20), &long()).unwrap();
    assert_eq!(a.classification, Classification::StableLimitCycle);
    assert!(a.max_abs < 1.0);
    assert_eq!(a.tail_period, Some(1));
}

#[test]
fn duffing_period_doubling_is_subharmonic() {
    for (gamma, k) in [(0.28, 2), (0.29, 4)] {
        let a = analyse(&duffing(gamma), &long()).unwrap();
        assert_eq!(a.classification, Classification::Subharmonic { periods: k }, "γ = {gamma}");
        // The period-1 orbit still exists, and is unstable.
        if !a.multipliers.is_empty() {
            assert!(a.max_abs > 1.0, "γ = {gamma}: {}", a.max_abs);
        }
    }
}

#[test]
fn duffing_chaos_is_chaotic_for_both_estimators() {
    for method in [Method::Shooting, Method::Lstsq] {
        let a = analyse(&duffing(0.50), &FloquetOptions { method, ..long() }).unwrap();
        assert_eq!(a.classification, Classification::Chaotic, "{method:?}");
        assert_eq!(a.tail_period, None);
    }
}

#[test]
fn a_blow_up_is_diverged_not_an_error() {
    // RK4 far beyond its stability limit (ω dt = 20 × 2 s / 10 = 4).
    let osc = ForcedOscillator { stiffness: 400.0, steps_per_period: 10, ..ForcedOscillator::default() };
    let a = analyse(&osc, &FloquetOptions::default()).unwrap();
    assert_eq!(a.classification, Classification::Diverged);
    assert!(a.diverged.is_some() && a.multipliers.is_empty());
}

#[test]
fn shooting_refuses_a_map_with_hidden_state() {
    let model = PlanarModel::new(Params::default(), FrictionMode::Paper).unwrap();
    let system =
        PlanarPoincare::new(model, PlanarConfig { running_freq_hz: 5.0, ..PlanarConfig::default() }).unwrap();
    assert!(matches!(analyse(&system, &FloquetOptions::default()), Err(ModelError::Unsupported(_))));
    // The paper's transient least squares is fine with it.
    let o = FloquetOptions {
        method: Method::Lstsq,
        samples: Samples::Transient,
        transient_periods: 8,
        ..FloquetOptions::default()
    };
    assert!(analyse(&system, &o).is_ok());
}
