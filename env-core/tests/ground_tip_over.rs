//! The paper asks for stable ground running at every frequency up to 7 Hz, where the robot
//! enters the water. With the default DC motors a trot from rest on ground does not tip over
//! within 10 s at 1–7 Hz from any of 16 start phases (the README's 64-start table comes from
//! `waterrunner baselines`; measured over 32 phases: at most 35° of roll or pitch, far from the
//! 60° of a tip-over), and the ground pushes a leg with at most 10× the robot's weight (median
//! over the starts of each run's peak) at 7 Hz. One run's peak is an extreme of its impacts
//! (6.9–14.1 weights over 128 phases, median 9.1): the median is over 16 starts, not 8.

use env_core::prelude::*;
use env_core::spatial::{SpatialModel, SpatialOptions, LEGS};
use std::f64::consts::TAU;

#[test]
fn trots_from_1_to_7_hz_do_not_tip_over_on_ground() {
    let m = SpatialModel::new(Params::default(), SpatialOptions::default()).unwrap();
    let (terrain, dt) = (Terrain::default(), 6.25e-4);
    let weight = m.mass() * m.params().gravity;
    for freq in 1..=7 {
        let cmd = Command::trot(freq as f64);
        let mut peaks = Vec::new();
        for k in 0..16 {
            let mut s = m.initial_state(&cmd, 0.0, TAU * k as f64 / 16.0 + 0.1, 0.0).unwrap();
            s.set_crank_speeds(0.0);
            let mut peak: f64 = 0.0;
            for step in 0..(10.0 / dt) as usize {
                let r = m.step(&terrain, &mut s, &cmd, dt).unwrap();
                let (roll, pitch, _) = s.orientation().euler_angles();
                assert!(
                    roll.abs() < 60f64.to_radians() && pitch.abs() < 60f64.to_radians(),
                    "{freq} Hz, start {k}: tipped over at {:.2} s",
                    s.t
                );
                if step as f64 * dt > 0.5 {
                    peak = (0..LEGS).map(|i| r.ground_force[i]).fold(peak, f64::max);
                }
            }
            assert!(s.x[0] > 0.1 * freq as f64, "{freq} Hz, start {k}: walked only {} m", s.x[0]);
            peaks.push(peak / weight);
        }
        peaks.sort_by(f64::total_cmp);
        let median = 0.5 * (peaks[7] + peaks[8]);
        eprintln!("{freq} Hz: peak leg force {median:.1} (median) … {:.1} weights", peaks[15]);
        if freq == 7 {
            assert!(median <= 10.0, "7 Hz: peak leg force {median} weights");
        }
    }
}
