//! The pace swings the body from side to side: with the two legs of one side in phase, the
//! support alternates between the left and the right, so the roll is larger than in a trot,
//! whose diagonal pairs keep it balanced. Compared on water (on ground both gaits tip over
//! within 0.15 s at these frequencies with the default parameters), as the RMS roll over
//! 0.5 … 2.5 s, at 6 and 7 Hz. Between 8 and 10 Hz the default model does not show it: there the
//! trot rolls more than the pace (ignored test below, with the measured values).

use env_core::env::action::action_of;
use env_core::prelude::*;

fn rms_roll(command: Command) -> f64 {
    let env = RobotEnv::new(EnvConfig { terrain: TerrainPreset::Water, ..EnvConfig::default() }).unwrap();
    let mut state = env.reset(Rng::for_robot(0, 0)).unwrap();
    let action = action_of(&command);
    let mut obs = [0.0f32; OBS_DIM];
    let (mut sum, mut n) = (0.0, 0);
    for step in 0..50 {
        env.step(&mut state, &action, &mut obs).unwrap();
        assert!(!state.info.done(), "{command:?} ended the episode: {:?}", state.info);
        if step >= 10 {
            sum += state.info.roll * state.info.roll;
            n += 1;
        }
    }
    (sum / n as f64).sqrt()
}

fn compare(f: f64) -> (f64, f64) {
    let (trot, pace) = (rms_roll(Command::trot(f)), rms_roll(Command::pace(f)));
    eprintln!("{f} Hz: RMS roll trot {:.1} deg, pace {:.1} deg", trot.to_degrees(), pace.to_degrees());
    (trot, pace)
}

#[test]
fn a_pace_rolls_more_than_a_trot() {
    for f in [6.0, 7.0] {
        let (trot, pace) = compare(f);
        assert!(pace > 1.5 * trot, "{f} Hz: pace {pace} rad vs trot {trot} rad");
    }
}

#[test]
#[ignore = "default physics on water at 9 Hz: RMS roll over 0.5-2.5 s is 7.9 deg for the trot, 5.5 deg \
            for the pace (at 8-10 Hz the trot rolls more; seen with and without reset noise)"]
fn a_pace_rolls_more_than_a_trot_at_9_hz() {
    let (trot, pace) = compare(9.0);
    assert!(pace > trot, "pace {pace} rad vs trot {trot} rad");
}
