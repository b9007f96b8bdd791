//! Throughput of the spatial robot and of the batch: physics steps per second of one robot
//! (Lawson RK4 at the default dt = 6.25e-4 s), and control steps per second (robot-steps: N
//! robots × one 0.05 s control step of 80 physics steps each) for N = 1, 16, 64, 256 on rayon
//! pools of 1 and 2
//! threads. Every robot trots at 11 Hz on water (the case where none ends its episode); robots
//! whose episode ends are reset by mask inside the loop, as a vector env does. Prints the state
//! bytes per robot first.
//!
//! Run: `cargo bench -p env-core --bench batch` (about a minute).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use env_core::env::action::action_of;
use env_core::prelude::*;
use std::hint::black_box;
use std::time::Duration;

fn water_config() -> EnvConfig {
    EnvConfig { terrain: TerrainPreset::Water, ..EnvConfig::default() }
}

fn physics_step(c: &mut Criterion) {
    let model = SpatialModel::new(Params::default(), SpatialOptions::default()).unwrap();
    let terrain = Terrain::uniform(Surface::Water);
    let command = Command::trot(11.0);
    let start = model.initial_state(&command, 0.0, 0.0, 0.0).unwrap();
    let mut state = start.clone();
    let mut group = c.benchmark_group("physics_step");
    group.throughput(Throughput::Elements(1));
    group.bench_function("one_robot_trot_11hz_water", |b| {
        b.iter(|| {
            match model.step(&terrain, &mut state, &command, EnvConfig::default().dt) {
                Ok(r) if r.body_depth <= 0.0 => {}
                _ => state = start.clone(),
            }
            black_box(&state);
        })
    });
    group.finish();
}

fn control_step(c: &mut Criterion) {
    let probe = Batch::new(water_config(), 1).unwrap();
    println!(
        "state bytes per robot: {} (RobotState record {} + track storage)",
        probe.state_bytes_per_robot(),
        std::mem::size_of::<RobotState>()
    );
    let mut group = c.benchmark_group("control_step");
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        for n in [1usize, 16, 64, 256] {
            let mut batch = Batch::new(water_config(), n).unwrap();
            let mut obs = vec![0.0f32; n * OBS_DIM];
            let (mut reward, mut terminated, mut truncated) =
                (vec![0.0f32; n], vec![false; n], vec![false; n]);
            let mut mask = vec![false; n];
            let actions = action_of(&Command::trot(11.0)).repeat(n);
            batch.reset(0, &mut obs).unwrap();
            group.throughput(Throughput::Elements(n as u64));
            group.bench_with_input(BenchmarkId::new(format!("{threads}_threads"), n), &n, |b, _| {
                pool.install(|| {
                    b.iter(|| {
                        batch.step(&actions, &mut obs, &mut reward, &mut terminated, &mut truncated).unwrap();
                        for i in 0..n {
                            mask[i] = terminated[i] || truncated[i];
                        }
                        batch.reset_mask(&mask, &mut obs).unwrap();
                        black_box(&obs);
                    })
                })
            });
        }
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(2));
    targets = physics_step, control_step
}
criterion_main!(benches);
