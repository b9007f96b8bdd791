//! Bad input is a typed error that names what is wrong, and changes nothing: an invalid
//! configuration names its field, a wrong buffer length names the buffer, a NaN or infinite
//! action names the robot and the element and leaves every robot's state as it was.

use env_core::env::{Randomization, ResetNoise, UniformRange};
use env_core::model::terrain::Surface;
use env_core::prelude::*;

fn option_name(config: EnvConfig) -> String {
    match Batch::new(config, 2) {
        Err(ModelError::InvalidOption { name, .. }) => name,
        Err(ModelError::InvalidParam { name, .. }) => name,
        Err(ModelError::Terrain(what)) => format!("terrain: {what}"),
        Err(other) => panic!("unexpected error {other}"),
        Ok(_) => panic!("accepted"),
    }
}

#[test]
fn invalid_configurations_name_their_field() {
    let d = EnvConfig::default;
    assert_eq!(option_name(EnvConfig { control_dt: 0.0501, ..d() }), "control_dt");
    assert_eq!(option_name(EnvConfig { control_dt: -1.0, ..d() }), "control_dt");
    assert_eq!(option_name(EnvConfig { dt: f64::NAN, ..d() }), "dt");
    let mut c = d();
    c.reward.energy = -1.0;
    assert_eq!(option_name(c), "reward.energy");
    let mut c = d();
    c.termination.max_pitch = 2.0;
    assert_eq!(option_name(c), "termination.max_pitch");
    let mut c = d();
    c.params.ei = 0.0;
    assert_eq!(option_name(c), "ei");
    let r = Randomization { ei: Some(UniformRange::new(2e-3, 1e-3)), ..Randomization::default() };
    assert_eq!(option_name(EnvConfig { randomization: r, ..d() }), "randomization.ei");
    let r = Randomization { robot_mass: Some(UniformRange::new(-0.1, 0.1)), ..Randomization::default() };
    assert_eq!(option_name(EnvConfig { randomization: r, ..d() }), "randomization.robot_mass");
    let noise = ResetNoise { yaw: -0.1, ..ResetNoise::default() };
    assert_eq!(option_name(EnvConfig { reset_noise: noise, ..d() }), "reset_noise.yaw");
    assert_eq!(option_name(EnvConfig { initial_freq_hz: 20.0, ..d() }), "initial_freq_hz");
    assert_eq!(option_name(EnvConfig { max_steps: Some(0), ..d() }), "max_steps");
    let mixed = env_core::env::MixedTrack { water: UniformRange::new(0.0, 1.0), ..Default::default() };
    assert_eq!(option_name(EnvConfig { terrain: TerrainPreset::Mixed(mixed), ..d() }), "mixed_track.water");
    let segments = TerrainPreset::Segments(vec![(Surface::Water, 1.0), (Surface::Ground, -2.0)]);
    assert!(option_name(EnvConfig { terrain: segments, ..d() }).contains("segment 1"));
    assert!(
        matches!(Batch::new(d(), 0), Err(ModelError::InvalidOption { name, .. }) if name == "num_robots")
    );
    // The motors, water, body and shore parameters (docs/model.md §9).
    let bad_params: [(&str, f64); 10] = [
        ("motor_resistance", -1.0),
        ("gear_ratio", 0.0),
        ("gear_efficiency", 1.5),
        ("motor_voltage", f64::INFINITY),
        ("crank_inertia", 0.0),
        ("shore_angle", f64::NAN),
        ("shore_angle", 2.0),
        ("body_density", 0.0),
        ("sink_depth", -0.01),
        ("rod_diameter", -1e-3),
    ];
    for (name, value) in bad_params {
        let mut c = d();
        c.params.set(name, value).unwrap();
        assert_eq!(option_name(c), name, "{name} = {value}");
    }
    assert_eq!(option_name(EnvConfig { start_speed: -1.0, ..d() }), "start_speed");
    let noise = ResetNoise { crank_jitter: f64::NAN, ..ResetNoise::default() };
    assert_eq!(option_name(EnvConfig { reset_noise: noise, ..d() }), "reset_noise.crank_jitter");
}

#[test]
fn wrong_buffer_lengths_name_the_buffer() {
    let n = 3;
    let mut batch =
        Batch::new(EnvConfig { terrain: TerrainPreset::Water, ..EnvConfig::default() }, n).unwrap();
    let mut obs = vec![0.0f32; n * OBS_DIM];
    let (mut r, mut te, mut tr) = (vec![0.0f32; n], vec![false; n], vec![false; n]);
    let a = vec![0.0f32; n * ACTION_DIM];
    let name = |e: ModelError| match e {
        ModelError::BufferLength { name, expected, got } => (name, expected, got),
        other => panic!("unexpected {other}"),
    };
    let e = batch.step(&a[1..], &mut obs, &mut r, &mut te, &mut tr).unwrap_err();
    assert_eq!(name(e), ("actions".to_string(), n * ACTION_DIM, n * ACTION_DIM - 1));
    let e = batch.step(&a, &mut obs[..OBS_DIM], &mut r, &mut te, &mut tr).unwrap_err();
    assert_eq!(name(e).0, "obs_out");
    let e = batch.step(&a, &mut obs, &mut r[..2], &mut te, &mut tr).unwrap_err();
    assert_eq!(name(e).0, "reward_out");
    let e = batch.step(&a, &mut obs, &mut r, &mut [false; 4], &mut tr).unwrap_err();
    assert_eq!(name(e).0, "terminated_out");
    let e = batch.step(&a, &mut obs, &mut r, &mut te, &mut []).unwrap_err();
    assert_eq!(name(e).0, "truncated_out");
    let e = batch.reset_mask(&[true; 2], &mut obs).unwrap_err();
    assert_eq!(name(e).0, "mask");
    let e = batch.reset(0, &mut obs[1..]).unwrap_err();
    assert_eq!(name(e).0, "obs_out");
    let mut info = BatchInfo::new(n);
    info.power.pop();
    assert_eq!(name(batch.write_info(&mut info).unwrap_err()).0, "info.power");
    assert_eq!(batch.info(0).steps, 0, "nothing was stepped");
}

#[test]
fn a_non_finite_action_names_the_robot_and_steps_nobody() {
    let n = 4;
    let mut batch =
        Batch::new(EnvConfig { terrain: TerrainPreset::Water, ..EnvConfig::default() }, n).unwrap();
    let mut obs = vec![0.0f32; n * OBS_DIM];
    let (mut r, mut te, mut tr) = (vec![0.0f32; n], vec![false; n], vec![false; n]);
    batch.reset(3, &mut obs).unwrap();
    let good = vec![0.5f32; n * ACTION_DIM];
    batch.step(&good, &mut obs, &mut r, &mut te, &mut tr).unwrap();
    let before: Vec<_> = (0..n).map(|i| batch.robot(i).physics.clone()).collect();
    let obs_before = obs.clone();
    for (robot, element, value) in [(2, 1, f32::NAN), (3, 0, f32::INFINITY), (0, 3, f32::NEG_INFINITY)] {
        let mut a = good.clone();
        a[robot * ACTION_DIM + element] = value;
        match batch.step(&a, &mut obs, &mut r, &mut te, &mut tr) {
            Err(ModelError::NonFiniteAction { robot: i, element: e, .. }) => {
                assert_eq!((i, e), (robot, element))
            }
            other => panic!("expected NonFiniteAction, got {other:?}"),
        }
        for (i, b) in before.iter().enumerate() {
            assert_eq!(&batch.robot(i).physics, b, "robot {i} unchanged");
            assert_eq!(batch.info(i).steps, 1);
        }
        assert_eq!(obs, obs_before, "outputs untouched");
    }
    // Out-of-range finite actions are clipped, not errors.
    let wild = vec![7.0f32; n * ACTION_DIM];
    batch.step(&wild, &mut obs, &mut r, &mut te, &mut tr).unwrap();
    assert_eq!(obs[env_core::env::obs_idx::COMMAND], 12.0);
    // A single robot names itself robot 0.
    let env = RobotEnv::new(EnvConfig::default()).unwrap();
    let mut s = env.reset(Rng::for_robot(0, 0)).unwrap();
    let e = env.step(&mut s, &[0.0, f32::NAN, 0.0, 0.0], &mut [0.0; OBS_DIM]).unwrap_err();
    assert!(matches!(e, ModelError::NonFiniteAction { robot: 0, element: 1, .. }));
    assert!(e.to_string().contains("robot 0: action[1]"), "{e}");
}
