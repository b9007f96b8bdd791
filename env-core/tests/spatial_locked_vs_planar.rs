//! With rotations and lateral motion locked and a trot, the spatial robot is the planar model
//! (docs/model.md §1): x(t), height and θ_t(t) agree within 1e-3 relative over 1 s.

use env_core::prelude::*;
use env_core::spatial::{idx, SpatialModel, SpatialOptions};

fn compare(params: Params, freq_hz: f64) -> (f64, f64, f64) {
    // A step at which both schemes (RK4 for the planar model, Lawson RK4 for the spatial one) have
    // converged: the 5 Hz case hops irregularly (joint contacts), so step-size differences grow.
    let config =
        PlanarConfig { running_freq_hz: freq_hz, duration_s: 1.0, dt_s: 5e-5, ..PlanarConfig::default() };
    let planar = PlanarModel::new(params.clone(), FrictionMode::Regularized).unwrap().run(&config).unwrap();
    let options = SpatialOptions { locked: true, tail: false, body_contact: false, kinematic_cranks: true };
    let model = SpatialModel::new(params, options).unwrap();
    let command = Command::trot(freq_hz);
    let mut state = model.initial_state(&command, 0.0, 0.0, 0.0).unwrap();
    let terrain = Terrain::default();
    let scale = |f: &dyn Fn(&[f64; 8]) -> f64| planar.state.iter().map(|s| f(s).abs()).fold(0.0, f64::max);
    let (sx, sy, sth) = (scale(&|s| s[0]), scale(&|s| s[1]), scale(&|s| s[4].abs().max(s[6].abs())));
    let (mut ex, mut ey, mut eth) = (0.0_f64, 0.0_f64, 0.0_f64);
    for (i, p) in planar.state.iter().enumerate() {
        if i > 0 {
            model.step(&terrain, &mut state, &command, planar.dt_s).unwrap();
        }
        assert!((state.t - planar.t[i]).abs() < 1e-9);
        ex = ex.max((state.x[0] - p[0]).abs() / sx);
        ey = ey.max((state.x[2] - p[1]).abs() / sy);
        // Pair 0 = FL (and HR), pair 1 = FR (and HL).
        eth = eth.max((state.x[idx::THETA] - p[4]).abs() / sth);
        eth = eth.max((state.x[idx::THETA + 1] - p[6]).abs() / sth);
        eth = eth.max((state.x[idx::THETA + 3] - p[4]).abs() / sth);
    }
    (ex, ey, eth)
}

#[test]
fn locked_trot_reproduces_the_planar_model() {
    for (params, f) in [
        (Params { ei: 7.65e-4, joint_contact: 0.0, ..Params::default() }, 3.0),
        (Params { ei: 1.22e-3, ..Params::default() }, 5.0),
        (Params { ei: 6e-3, ..Params::default() }, 7.0),
    ] {
        let (ex, ey, eth) = compare(params, f);
        assert!(ex < 1e-3 && ey < 1e-3 && eth < 1e-3, "{f} Hz: x {ex:e}, height {ey:e}, theta {eth:e}");
    }
}
