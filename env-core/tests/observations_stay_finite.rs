//! Observations, rewards and information stay finite whatever the actions: 16 robots under
//! random and out-of-range actions on mixed tracks (half of them starting on water) with wide
//! domain randomisation (the beach slope too), reset by mask
//! when done, for 400 control steps; the reward is always the sum of its reported terms. And a
//! robot whose state blows up (pads so stiff that the physics step cannot follow them) is
//! terminated with the `diverged` flag, its observation still finite.

use env_core::env::{MixedTrack, Randomization, ResetNoise, UniformRange};
use env_core::prelude::*;

#[test]
fn random_actions_never_give_non_finite_outputs() {
    let n = 16;
    let config = EnvConfig {
        control_dt: 0.01,
        terrain: TerrainPreset::Mixed(MixedTrack { water_first: 0.5, ..MixedTrack::default() }),
        randomization: Randomization {
            ei: Some(UniformRange::new(2e-4, 6e-3)),
            k_d: Some(UniformRange::new(0.0, 0.01)),
            mu_k: Some(UniformRange::new(0.1, 0.8)),
            robot_mass: Some(UniformRange::new(0.05, 0.2)),
            c_d_star: Some(UniformRange::new(0.3, 1.2)),
            shore_angle: Some(UniformRange::new(0.05, 1.5)),
        },
        reset_noise: ResetNoise {
            crank_phase: 3.0,
            crank_jitter: 0.1,
            yaw: 0.5,
            velocity: 0.3,
            height: 0.02,
        },
        max_steps: Some(150),
        ..EnvConfig::default()
    };
    let mut batch = Batch::new(config, n).unwrap();
    let mut obs = vec![0.0f32; n * OBS_DIM];
    let (mut reward, mut terminated, mut truncated) = (vec![0.0f32; n], vec![false; n], vec![false; n]);
    let mut info = BatchInfo::new(n);
    batch.reset(123, &mut obs).unwrap();
    let mut rng = Rng::new(8);
    let mut ends = 0;
    for t in 0..400 {
        let actions: Vec<f32> = (0..n * ACTION_DIM).map(|_| rng.uniform(-3.0, 3.0) as f32).collect();
        batch.step(&actions, &mut obs, &mut reward, &mut terminated, &mut truncated).unwrap();
        batch.write_info(&mut info).unwrap();
        assert!(obs.iter().all(|v| v.is_finite()), "observation at step {t}");
        assert!(reward.iter().all(|v| v.is_finite()), "reward at step {t}");
        for (i, r) in reward.iter().enumerate() {
            let sum = info.reward_forward[i]
                + info.reward_energy[i]
                + info.reward_attitude[i]
                + info.reward_alive[i];
            assert!((r - sum).abs() <= 1e-5 * (1.0 + r.abs()), "reward = sum of terms");
            assert!(info.power[i].is_finite() && info.power[i] >= 0.0 && info.distance[i].is_finite());
        }
        let mask: Vec<bool> = terminated.iter().zip(&truncated).map(|(a, b)| *a || *b).collect();
        ends += mask.iter().filter(|&&m| m).count();
        batch.reset_mask(&mask, &mut obs).unwrap();
        assert!(obs.iter().all(|v| v.is_finite()), "reset observation at step {t}");
    }
    assert!(ends > n, "episodes ended and restarted ({ends})");
}

#[test]
fn a_blown_up_robot_is_terminated_as_diverged() {
    // A contact law 4e7 times stiffer (a = 1e16 N/m³): the loaded pad tip's contact frequency
    // √(3 a δ² γ² r_l² / 𝓘_eff) ≈ 2e4 rad/s is far beyond RK4's reach at dt = 6.25e-4 s (stable
    // for ω dt < 2.8; the step treats only the pad's own spring and damper exactly), so the
    // motion explodes.
    let mut config = EnvConfig { terrain: TerrainPreset::Ground, ..EnvConfig::default() };
    config.params.contact_a = 1e16;
    // Never "flipped" (|roll| ≤ π and |pitch| ≤ π/2 always), so that it runs until it diverges.
    config.termination.max_roll = std::f64::consts::PI;
    config.termination.max_pitch = std::f64::consts::FRAC_PI_2;
    let env = RobotEnv::new(config).unwrap();
    let mut state = env.reset(Rng::for_robot(0, 0)).unwrap();
    let mut obs = [0.0f32; OBS_DIM];
    for _ in 0..100 {
        env.step(&mut state, &[1.0, 1.0, 1.0, 0.0], &mut obs).unwrap();
        assert!(obs.iter().all(|v| v.is_finite()));
        if state.info.done() {
            break;
        }
    }
    assert_eq!(state.info.end, Some(EpisodeEnd::Diverged), "{:?}", state.info);
    assert!(state.info.terminated() && state.info.reward.is_finite());
    assert_eq!(state.info.terms.alive, 0.0, "no alive bonus on a failure");
    assert!(state.physics.x.iter().all(|v| v.is_finite()), "the last finite state is kept");
}
