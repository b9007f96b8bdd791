//! The pace swings the body from side to side: with the two legs of one side in phase, the
//! support alternates between the left and the right, so the roll is larger than in a trot,
//! whose diagonal pairs keep it balanced. Compared on water from the running start, as the RMS
//! roll over 0.5 … 2.5 s from the same starts, at 8–11 Hz (below 8 Hz both sink).

use env_core::env::action::action_of;
use env_core::prelude::*;

/// The RMS roll (rad) of `command` held from the reset with `seed`, or None if the episode ended
/// within the 2.5 s.
fn rms_roll(env: &RobotEnv, seed: u64, command: Command) -> Option<f64> {
    let mut state = env.reset(Rng::for_robot(seed, 0)).unwrap();
    let action = action_of(&command);
    let mut obs = [0.0f32; OBS_DIM];
    let (mut sum, mut n) = (0.0, 0);
    for step in 0..50 {
        env.step(&mut state, &action, &mut obs).unwrap();
        if state.info.done() {
            return None;
        }
        if step >= 10 {
            sum += state.info.roll * state.info.roll;
            n += 1;
        }
    }
    Some((sum / n as f64).sqrt())
}

#[test]
fn a_pace_rolls_more_than_a_trot() {
    // Over 16 starts at each frequency: the median of the pace's RMS roll over the trot's from
    // the same start is above 2 (measured on 64 starts: medians 7.2, 5.3, 4.3 and 3.0 at 8–11 Hz,
    // trot 0.2–0.8°, pace 0.4–3.8° RMS; the ratio of a single start is as low as 1.2 at 10 Hz).
    // At 8 Hz a pace sinks now and then (3 of 64 starts): at least 12 of 16 must run the 2.5 s.
    let env = RobotEnv::new(EnvConfig { terrain: TerrainPreset::Water, ..EnvConfig::default() }).unwrap();
    for f in [8.0, 9.0, 10.0, 11.0] {
        let mut ratios: Vec<f64> = (0..16)
            .filter_map(|seed| {
                Some(rms_roll(&env, seed, Command::pace(f))? / rms_roll(&env, seed, Command::trot(f))?)
            })
            .collect();
        ratios.sort_by(f64::total_cmp);
        assert!(ratios.len() >= 12, "{f} Hz: only {} of 16 starts ran 2.5 s", ratios.len());
        let median = 0.5 * (ratios[(ratios.len() - 1) / 2] + ratios[ratios.len() / 2]);
        eprintln!(
            "{f} Hz: pace / trot RMS roll median {median:.2} ({:.2} … {:.2})",
            ratios[0],
            ratios[ratios.len() - 1]
        );
        assert!(median > 2.0, "{f} Hz: the pace rolls {median} times as much as the trot (median)");
    }
}
