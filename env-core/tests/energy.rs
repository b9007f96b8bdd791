//! Energy bookkeeping of the planar model: with the cranks still and every dissipation off
//! (K_d = 0, contact damping b = 0, μ = 0, end-stop damping 0) mechanical energy is conserved;
//! with dissipation on it never rises.

use env_core::prelude::*;

fn conservative() -> Params {
    Params {
        k_d: 0.0,
        contact_b: 0.0,
        mu_s: 0.0,
        mu_k: 0.0,
        fold_damping: 0.0,
        ei: 7.65e-4,
        ..Params::default()
    }
}

fn still(duration_s: f64, clearance: f64, theta: [f64; 2], dt_s: f64) -> PlanarConfig {
    PlanarConfig {
        running_freq_hz: 0.0,
        duration_s,
        dt_s,
        initial_clearance_m: clearance,
        initial_theta_t: theta,
        ..PlanarConfig::default()
    }
}

fn rel_drift(energy: &[f64], scale: f64) -> f64 {
    energy.iter().map(|e| (e - energy[0]).abs()).fold(0.0, f64::max) / scale
}

#[test]
fn free_pad_oscillation_keeps_its_energy() {
    // Gravity off and the robot in the air: only the pads oscillate.
    let params = Params { gravity: 0.0, ..conservative() };
    let run = PlanarModel::new(params, FrictionMode::Regularized)
        .unwrap()
        .run(&still(1.0, 0.05, [0.4, -0.3], 1e-4))
        .unwrap();
    let e0 = run.energy[0];
    assert!(e0 > 0.0);
    assert!(rel_drift(&run.energy, e0) < 1e-6, "drift {}", rel_drift(&run.energy, e0));
    // It did oscillate.
    assert!(run.state.iter().any(|s| s[4] < 0.0));
}

#[test]
fn bouncing_on_the_ground_keeps_its_energy_without_dissipation() {
    // Dropped from 1 cm, pads pre-bent: contact springs, pads and gravity exchange energy.
    let model = PlanarModel::new(conservative(), FrictionMode::Regularized).unwrap();
    let run = model.run(&still(1.0, 0.01, [0.2, 0.1], 2.5e-5)).unwrap();
    let scale = model.mass() * 9.81 * 0.01; // the drop's energy
    assert!(run.contact.iter().any(|c| c[0] || c[1]), "it lands");
    assert!(rel_drift(&run.energy, scale) < 1e-6, "drift {}", rel_drift(&run.energy, scale));
}

#[test]
fn energy_never_rises_with_dissipation_on() {
    for friction in [FrictionMode::Regularized, FrictionMode::Paper] {
        let model = PlanarModel::new(Params { ei: 7.65e-4, ..Params::default() }, friction).unwrap();
        let run = model.run(&still(1.0, 0.02, [0.3, -0.2], 2.5e-5)).unwrap();
        let scale = run.energy[0].abs().max(1e-3);
        let worst_rise = run.energy.windows(2).map(|w| w[1] - w[0]).fold(f64::NEG_INFINITY, f64::max);
        assert!(worst_rise < 1e-9 * scale, "{friction:?}: energy rose by {worst_rise}");
        assert!(run.energy.last().unwrap() < &(run.energy[0] - 1e-3), "{friction:?}: it dissipates");
    }
}
