//! Parallel sweeps give bit-identical results whatever the number of threads (rayon pools of 1
//! and 2), and equal to the same runs made one by one.

use env_core::analysis::footpad::{distance_per_step_grid, peak_pressures};
use env_core::prelude::*;

fn in_pool<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> R {
    rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap().install(f)
}

#[test]
fn distance_grid_is_independent_of_the_thread_count() {
    let params = Params { joint_contact: 0.0, ..Params::default() };
    let (ei, f) = ([2.27e-4, 1.22e-3, 6e-3], [2.0, 5.0]);
    let grid = |threads| {
        in_pool(threads, || distance_per_step_grid(&params, FrictionMode::Regularized, &ei, &f, 1.0).unwrap())
    };
    let one = grid(1);
    assert_eq!(one, grid(2));
    // Cell (i, k) is the run of EI i at frequency k.
    let model = PlanarModel::new(Params { ei: ei[1], ..params.clone() }, FrictionMode::Regularized).unwrap();
    let single = model
        .run(&PlanarConfig { running_freq_hz: f[1], duration_s: 1.0, ..PlanarConfig::default() })
        .unwrap()
        .summary
        .distance_per_step_m;
    assert_eq!(one[1][1].to_bits(), single.to_bits());
}

#[test]
fn pressure_sweep_is_independent_of_the_thread_count() {
    let params = Params::default();
    let run = |threads| in_pool(threads, || peak_pressures(&params, &[7.0, 9.0, 11.0], 0.5, 1.0).unwrap());
    let one = run(1);
    assert_eq!(one, run(2));
    assert!(one.windows(2).all(|w| w[1] > w[0]), "pressure rises with frequency: {one:?}");
}
