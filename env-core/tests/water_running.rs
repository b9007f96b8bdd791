//! Running on water needs speed (docs/model.md §5: the feet carry a 100 g robot from about 7–8 Hz): an
//! 11 Hz trot crosses a 2 m water segment without sinking or tipping over, from the running
//! start on the water and from rest on 0.5 m of ground before it (with the kinematic cranks of
//! before the DC motors it tipped over on the ground first); a 3 Hz trot sinks.

use env_core::env::action::action_of;
use env_core::env::ResetNoise;
use env_core::model::terrain::Surface;
use env_core::prelude::*;

/// Hold `command` until the episode ends or `seconds` pass; the final info.
fn run(
    terrain: TerrainPreset,
    reset_noise: ResetNoise,
    seed: u64,
    command: Command,
    seconds: f64,
) -> StepInfo {
    let env = RobotEnv::new(EnvConfig { terrain, reset_noise, ..EnvConfig::default() }).unwrap();
    let mut state = env.reset(Rng::for_robot(seed, 0)).unwrap();
    let action = action_of(&command);
    let mut obs = [0.0f32; OBS_DIM];
    let steps = (seconds / env.config().control_dt).round() as usize;
    for _ in 0..steps {
        env.step(&mut state, &action, &mut obs).unwrap();
        assert!(obs.iter().all(|v| v.is_finite()));
        if state.info.done() {
            break;
        }
    }
    state.info
}

#[test]
fn an_11_hz_trot_crosses_2_m_of_water() {
    let water = TerrainPreset::Segments(vec![(Surface::Water, 2.0)]);
    let info = run(water.clone(), ResetNoise::default(), 0, Command::trot(11.0), 4.0);
    assert_eq!(info.end, Some(EpisodeEnd::Success), "{info:?}");
    assert!(info.distance >= 2.0);
    let seconds = info.steps as f64 * 0.05;
    assert!(seconds < 3.0, "crossed in {seconds} s");
    // And from perturbed starts.
    let noise = ResetNoise { crank_phase: 0.3, crank_jitter: 0.1, yaw: 0.05, velocity: 0.0, height: 0.003 };
    for seed in 1..5 {
        let info = run(water.clone(), noise, seed, Command::trot(11.0), 4.0);
        assert_eq!(info.end, Some(EpisodeEnd::Success), "seed {seed}: {info:?}");
    }
}

#[test]
fn a_3_hz_trot_sinks() {
    let info = run(TerrainPreset::Water, ResetNoise::default(), 0, Command::trot(3.0), 2.0);
    assert_eq!(info.end, Some(EpisodeEnd::Sank), "{info:?}");
    assert!(info.distance < 0.5);
}

#[test]
fn an_11_hz_trot_from_ground_crosses_2_m_of_water() {
    let track = vec![(Surface::Ground, 0.5), (Surface::Water, 2.0), (Surface::Ground, 0.5)];
    let info = run(TerrainPreset::Segments(track), ResetNoise::default(), 0, Command::trot(11.0), 6.0);
    assert_eq!(info.end, Some(EpisodeEnd::Success), "{info:?}");
}
