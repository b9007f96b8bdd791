//! The crossing terms of the reward (off by default): the success bonus comes once, on the step
//! that reaches the end; the failure penalty once, on the failing step; the progress term pays
//! each metre of new ground once (its sum is the furthest distance reached); the action-rate
//! term is the mean squared change of the command in action units, offsets wrapped.

use env_core::env::action::action_of;
use env_core::env::RewardWeights;
use env_core::model::terrain::Surface;
use env_core::prelude::*;

fn weights() -> RewardWeights {
    RewardWeights { success: 10.0, failure: 5.0, progress: 2.0, action_rate: 0.5, ..RewardWeights::default() }
}

#[test]
fn success_and_progress_pay_once() {
    let terrain = TerrainPreset::Segments(vec![(Surface::Water, 0.3)]);
    let env = RobotEnv::new(EnvConfig { terrain, reward: weights(), ..EnvConfig::default() }).unwrap();
    let mut s = env.reset(Rng::for_robot(0, 0)).unwrap();
    let mut obs = [0.0f32; OBS_DIM];
    let (mut progress, mut success, mut furthest) = (0.0, 0.0, s.physics.x[0]);
    for _ in 0..40 {
        env.step(&mut s, &action_of(&Command::trot(11.0)), &mut obs).unwrap();
        furthest = furthest.max(s.physics.x[0]);
        progress += s.info.terms.progress;
        success += s.info.terms.success;
        assert!(s.info.terms.progress >= 0.0 && s.info.terms.failure == 0.0);
        assert_eq!(s.info.reward, s.info.terms.to_array().iter().sum::<f64>());
        if s.info.done() {
            break;
        }
    }
    assert!(s.info.is_success(), "{:?}", s.info);
    assert_eq!(success, 10.0, "the bonus once, on the last step");
    assert!((progress - 2.0 * (furthest - s.start_x)).abs() < 1e-12, "{progress} vs {furthest}");
}

#[test]
fn failure_is_penalised_once_and_a_changing_command_costs_its_squared_change() {
    let termination = env_core::env::Termination { max_roll: 0.1, max_pitch: 0.1 };
    let config =
        EnvConfig { terrain: TerrainPreset::Ground, termination, reward: weights(), ..EnvConfig::default() };
    let env = RobotEnv::new(config).unwrap();
    let mut s = env.reset(Rng::for_robot(0, 1)).unwrap();
    let mut obs = [0.0f32; OBS_DIM];
    // The reset command is a trot at initial_freq_hz (9 Hz); then alternate 12 Hz trot and a
    // 12 Hz bound (FR offset π → 0, HL π → π, HR 0 → π).
    let gaits = [Command::trot(12.0), Command::bound(12.0)];
    let mut previous = Command::trot(env.config().initial_freq_hz);
    for step in 0..60 {
        let command = gaits[step % 2];
        env.step(&mut s, &action_of(&command), &mut obs).unwrap();
        let da0 = 2.0 * (command.freq_hz - previous.freq_hz) / 11.0;
        let mut expected = da0 * da0;
        for (a, b) in command.offsets.iter().zip(&previous.offsets) {
            let d = (a - b).abs() / std::f64::consts::PI;
            let d = if d > 1.0 { 2.0 - d } else { d };
            expected += d * d;
        }
        assert!((s.info.terms.action_rate + 0.5 * expected / 4.0).abs() < 1e-9, "step {step}");
        previous = command;
        if s.info.done() {
            assert_eq!(s.info.end, Some(EpisodeEnd::Flipped));
            assert_eq!((s.info.terms.failure, s.info.terms.alive, s.info.terms.success), (-5.0, 0.0, 0.0));
            return;
        }
        assert_eq!(s.info.terms.failure, 0.0);
    }
    panic!("the tight limits tip the robot over within 60 steps");
}
