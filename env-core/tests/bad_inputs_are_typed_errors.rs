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
    assert!(matches!(Batch::new(d(), 0), Err(ModelError::InvalidOption { name, .. }) if name == "num_envs"));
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

/// The name, value and message of a refused request, which must come back at once (nothing was
/// allocated: the requests below would need gigabytes to terabytes).
fn too_large<T: std::fmt::Debug>(
    request: impl FnOnce() -> Result<T, ModelError>,
) -> (String, String, String) {
    let start = std::time::Instant::now();
    let e = request().unwrap_err();
    assert!(start.elapsed().as_secs_f64() < 0.5, "refused in {:?}", start.elapsed());
    let message = e.to_string();
    match e {
        ModelError::TooLarge { name, value, bytes, limit, .. } => {
            assert!(bytes > limit as f64, "{message}");
            assert!(message.contains("the limit is 2.15 GB (2 GiB) per request"), "{message}");
            (name, value, message)
        }
        other => panic!("expected TooLarge, got {other:?}"),
    }
}

#[test]
fn requests_too_large_to_hold_are_refused_before_allocating() {
    use env_core::analysis::footpad::distance_per_step_grid;
    use env_core::batch::parallel::{check_threads, MAX_THREADS};
    let model = || PlanarModel::new(Params::default(), FrictionMode::Regularized).unwrap();
    // An 8e4 s planar run records every one of its 4e8 steps for the summaries, whatever
    // record_every keeps of the trajectory.
    for record_every in [1, 1000] {
        let config =
            PlanarConfig { running_freq_hz: 3.0, duration_s: 8e4, record_every, ..Default::default() };
        let (name, value, message) = too_large(|| model().run(&config));
        assert_eq!((name.as_str(), value.as_str()), ("duration_s", "80000"));
        assert!(message.contains("e8 steps") && message.contains(" GB of memory"), "{message}");
    }
    // A Floquet transient of 5e8 periods.
    let config = PlanarConfig { running_freq_hz: 3.0, ..Default::default() };
    let system = PlanarPoincare::new(model(), config).unwrap();
    let options = FloquetOptions { transient_periods: 500_000_000, ..Default::default() };
    let (name, value, message) = too_large(|| analyse(&system, &options));
    assert_eq!((name.as_str(), value.as_str()), ("transient_periods", "500000000"));
    assert!(message.contains("GB of memory"), "{message}");
    let options = FloquetOptions {
        method: Method::Lstsq,
        perturbed_runs: 1_000_000,
        perturbed_periods: 1000,
        ..Default::default()
    };
    assert_eq!(too_large(|| analyse(&system, &options)).0, "perturbed_runs");
    // A stability map of 10⁴ × 10⁴ × 7 cells and a sweep of 10⁵ × 10⁵ runs, named by their
    // longest axis.
    let axis = |n: usize| (1..=n).map(|i| i as f64 * 1e-7).collect::<Vec<_>>();
    let spec = MapSpec { ei: axis(10_000), k_d: axis(20_000), ..MapSpec::default() };
    let (name, value, _) = too_large(|| stability_map(&spec));
    assert_eq!((name.as_str(), value.as_str()), ("k_d", "20000 values"));
    let (ei, f) = (axis(100_000), axis(200_000));
    let (name, _, _) =
        too_large(|| distance_per_step_grid(&Params::default(), FrictionMode::Regularized, &ei, &f, 1.0));
    assert_eq!(name, "freqs_hz");
    // A closed-loop gait analysis of 1e12 control steps.
    let env = RobotEnv::new(EnvConfig { terrain: TerrainPreset::Ground, ..EnvConfig::default() }).unwrap();
    let run = || env_core::analysis::gait::closed_loop_sections(&env, 0, 1_000_000_000_000, |_, _| Ok(()));
    assert_eq!(too_large(run).0, "control_steps");
    // Ten million robots (about 80 GB with their buffers).
    let (name, value, message) = too_large(|| Batch::new(EnvConfig::default(), 10_000_000));
    assert_eq!((name.as_str(), value.as_str()), ("num_envs", "10000000"));
    assert!(message.contains("10000000 robots"), "{message}");
    // A pool of a million threads; the bound itself is fine.
    assert_eq!(check_threads(MAX_THREADS as i64), Ok(MAX_THREADS));
    for threads in [1_000_000, 0, -1] {
        match check_threads(threads) {
            Err(e @ ModelError::InvalidOption { .. }) => {
                assert_eq!(e.field_name(), Some("num_threads"));
                assert!(
                    e.to_string().contains(&threads.to_string()) && e.to_string().contains("1024"),
                    "{e}"
                );
            }
            other => panic!("{threads} threads: {other:?}"),
        }
    }
}

#[test]
fn absurd_planar_inputs_are_refused_or_reported_as_diverged() {
    let run = |params: Params, freq: f64| {
        let config = PlanarConfig { running_freq_hz: freq, duration_s: 0.5, ..Default::default() };
        PlanarModel::new(params, FrictionMode::Regularized).and_then(|m| m.run(&config))
    };
    let d = Params::default;
    // A contact law 1e21 times too stiff blows the step up: reported, not 4e14 m of running.
    match run(Params { ei: 1e-3, contact_a: 1e30, ..d() }, 3.0) {
        Err(ModelError::Diverged { what, .. }) => assert!(what.contains("m/s (limit 50)"), "{what}"),
        other => panic!("expected Diverged, got {other:?}"),
    }
    // Crank frequencies beyond the drive's, masses of no robot, a ground link no crank-rocker has.
    let named = |r: Result<PlanarRun, ModelError>| match r {
        Err(e @ (ModelError::InvalidOption { .. } | ModelError::InvalidParam { .. })) => {
            (e.field_name().unwrap().to_owned(), e.to_string())
        }
        other => panic!("expected a named error, got {other:?}"),
    };
    let (name, message) = named(run(d(), 1e6));
    assert_eq!(name, "running_freq_hz");
    assert!(message.contains("1000000") && message.contains("motor_max_freq_hz = 15"), "{message}");
    for mass in [1e-30, 1e3] {
        let (name, message) = named(run(Params { robot_mass: mass, ..d() }, 3.0));
        assert_eq!(name, "robot_mass");
        assert!(message.contains(&mass.to_string()) && message.contains("[0.01, 10] kg"), "{message}");
    }
    let (name, message) = named(run(Params { l1: 0.5, ..d() }, 3.0));
    assert_eq!(name, "l1");
    assert!(message.contains("0.5") && message.contains("Grashof"), "{message}");
    assert_eq!(named(run(Params { l2: 0.05, ..d() }, 3.0)).0, "l2");
    // The env's physics step above the convergence study's largest converged step.
    for (dt, control_dt) in [(2e-3, 0.05), (2e-3, 1.0), (6.26e-4, 0.05008)] {
        let c = EnvConfig { dt, control_dt, ..EnvConfig::default() };
        match Batch::new(c, 2) {
            Err(e @ ModelError::InvalidOption { .. }) => {
                assert_eq!(e.field_name(), Some("dt"));
                assert!(e.to_string().contains("(0, 0.000625]"), "{e}");
            }
            other => panic!("dt = {dt}: {:?}", other.map(|_| ())),
        }
    }
}
