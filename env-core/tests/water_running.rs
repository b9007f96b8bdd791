//! Running on water needs speed (docs/model.md §5: the feet carry a 100 g robot from about 7–8 Hz): an
//! 11 Hz trot crosses a 2 m water segment without sinking or tipping over, from the running
//! start on the water (15 or more of 16 starts) and from rest on 0.5 m of ground before it (54 or
//! more of 64; with the kinematic cranks of before the DC motors it tipped over on the ground
//! first); a 3 Hz trot sinks.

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
    // A rate over 16 starts each from the default and from perturbed reset noise (measured: 256
    // of 256 each, in 1.65–1.7 s), not the outcome of one start.
    let water = TerrainPreset::Segments(vec![(Surface::Water, 2.0)]);
    let noise = ResetNoise { crank_phase: 0.3, crank_jitter: 0.1, yaw: 0.05, velocity: 0.0, height: 0.003 };
    for (name, noise) in [("default", ResetNoise::default()), ("perturbed", noise)] {
        let mut crossed = 0;
        for seed in 0..16 {
            let info = run(water.clone(), noise, seed, Command::trot(11.0), 4.0);
            if info.end == Some(EpisodeEnd::Success) {
                assert!(info.distance >= 2.0, "{info:?}");
                let seconds = info.steps as f64 * 0.05;
                assert!(seconds < 3.0, "{name} noise, seed {seed}: crossed in {seconds} s");
                crossed += 1;
            }
        }
        eprintln!("{name} noise: {crossed} of 16 crossed");
        assert!(crossed >= 15, "{name} noise: {crossed} of 16 crossed");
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
    // From rest some starts are slower (2.9–5.3 s) and a few tip over or time out: measured 490
    // of 512 starts crossed within 6 s (96 %), 60 of these 64.
    let track = vec![(Surface::Ground, 0.5), (Surface::Water, 2.0), (Surface::Ground, 0.5)];
    let crossed = (0..64)
        .filter(|&seed| {
            let info = run(
                TerrainPreset::Segments(track.clone()),
                ResetNoise::default(),
                seed,
                Command::trot(11.0),
                6.0,
            );
            info.end == Some(EpisodeEnd::Success)
        })
        .count();
    eprintln!("from ground: {crossed} of 64 crossed");
    assert!(crossed >= 54, "{crossed} of 64 crossed");
}
