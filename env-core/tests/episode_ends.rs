//! How episodes end, and what a finished robot does: reaching the track's end is a terminated
//! success that still earns the alive bonus; tipping over is a terminated failure without it;
//! `max_steps` truncates (not terminates); a finished robot that is stepped again stays as it
//! is, with reward 0 and the same flags, until it is reset; the info arrays say which end it was.

use env_core::env::action::action_of;
use env_core::model::terrain::Surface;
use env_core::prelude::*;

fn env(terrain: TerrainPreset, max_steps: Option<u32>) -> RobotEnv {
    RobotEnv::new(EnvConfig { terrain, max_steps, ..EnvConfig::default() }).unwrap()
}

fn run_until_done(env: &RobotEnv, state: &mut RobotState, command: Command, max: usize) {
    let mut obs = [0.0f32; OBS_DIM];
    for _ in 0..max {
        env.step(state, &action_of(&command), &mut obs).unwrap();
        if state.info.done() {
            return;
        }
    }
    panic!("not done after {max} steps: {:?}", state.info);
}

#[test]
fn reaching_the_end_of_the_track_is_a_success() {
    let env = env(TerrainPreset::Segments(vec![(Surface::Water, 0.3)]), None);
    let mut s = env.reset(Rng::for_robot(0, 0)).unwrap();
    run_until_done(&env, &mut s, Command::trot(11.0), 40);
    assert_eq!(s.info.end, Some(EpisodeEnd::Success));
    assert!(s.info.terminated() && !s.info.truncated() && s.info.is_success());
    assert!(s.physics.x[0] >= 0.3 && s.info.distance >= 0.3);
    assert_eq!(s.info.terms.alive, env.config().reward.alive);
}

#[test]
fn tipping_over_is_a_failure() {
    // With the default motors an 11 Hz trot keeps its feet on ground; tight limits make its
    // rocking count as tipping over.
    let termination = env_core::env::Termination { max_roll: 0.1, max_pitch: 0.1 };
    let config = EnvConfig { terrain: TerrainPreset::Ground, termination, ..EnvConfig::default() };
    let env = RobotEnv::new(config).unwrap();
    let mut s = env.reset(Rng::for_robot(0, 0)).unwrap();
    run_until_done(&env, &mut s, Command::trot(11.0), 40);
    assert_eq!(s.info.end, Some(EpisodeEnd::Flipped));
    let limit = env.config().termination.max_roll;
    assert!(s.info.roll.abs() > limit || s.info.pitch.abs() > limit, "{:?}", s.info);
    assert!(s.info.terminated() && !s.info.is_success());
    assert_eq!(s.info.terms.alive, 0.0);
    assert!(s.info.terms.attitude < 0.0);
}

#[test]
fn max_steps_truncates_and_a_finished_robot_stays_finished() {
    let n = 2;
    let config = EnvConfig { terrain: TerrainPreset::Water, max_steps: Some(5), ..EnvConfig::default() };
    let mut batch = Batch::new(config, n).unwrap();
    let mut obs = vec![0.0f32; n * OBS_DIM];
    let (mut reward, mut terminated, mut truncated) = (vec![0.0f32; n], vec![false; n], vec![false; n]);
    batch.reset(0, &mut obs).unwrap();
    let actions = action_of(&Command::trot(9.0)).repeat(n);
    for step in 1..=5 {
        batch.step(&actions, &mut obs, &mut reward, &mut terminated, &mut truncated).unwrap();
        assert_eq!(truncated, vec![step == 5; n], "step {step}");
        assert_eq!(terminated, vec![false; n]);
    }
    let mut info = BatchInfo::new(n);
    batch.write_info(&mut info).unwrap();
    assert_eq!(info.steps, vec![5; n]);
    assert!(!info.is_success[0] && !info.flipped[0] && !info.sank[0] && !info.diverged[0]);
    assert_eq!(info.body_surface, vec![1; n], "on water");

    let (physics, final_obs) = (batch.robot(0).physics.clone(), obs.clone());
    batch.step(&actions, &mut obs, &mut reward, &mut terminated, &mut truncated).unwrap();
    assert_eq!(batch.robot(0).physics, physics, "not advanced");
    assert_eq!(obs, final_obs, "same observation");
    assert_eq!(reward, vec![0.0; n]);
    assert_eq!(truncated, vec![true; n], "flags repeat");
    assert_eq!(batch.info(0).steps, 5);

    // Reset only robot 1: its row is a fresh start, robot 0's row is left as it was.
    batch.reset_mask(&[false, true], &mut obs).unwrap();
    assert_eq!(&obs[..OBS_DIM], &final_obs[..OBS_DIM]);
    assert_eq!(batch.info(1).steps, 0);
    assert!(!batch.info(1).done() && batch.info(0).done());
    batch.step(&actions, &mut obs, &mut reward, &mut terminated, &mut truncated).unwrap();
    assert_eq!(truncated, vec![true, false]);
    assert_ne!(reward[1], 0.0);
}
