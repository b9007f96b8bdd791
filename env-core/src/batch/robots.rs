//! [`Batch`]: N robots of one [`EnvConfig`], stepped in parallel (rayon, behind the `parallel`
//! feature), writing into the caller's buffers.
//!
//! **Layout.** The robots are a `Vec<RobotState>`, an array of structs: each robot's full state —
//! physical state, cranks, cavities, command, RNG, last step's info, and its own model (its
//! possibly randomised parameters with everything derived from them) — is one contiguous record
//! of [`Batch::state_bytes_per_robot`] bytes, plus its track's few segments on the heap
//! (allocated once, reused at every reset). One thread advances one robot through a whole
//! control step (`control_dt / dt` physics steps) touching only that record, the shared
//! read-only [`RobotEnv`] and the robot's rows of the output buffers.
//!
//! **Buffers.** Row-major: robot `i`'s action is `actions[4 i .. 4 i + 4]`, its observation
//! `obs_out[OBS_DIM i .. OBS_DIM (i + 1)]`. Every length is checked before anything is stepped
//! ([`ModelError::BufferLength`] names the argument), and so is every action
//! ([`ModelError::NonFiniteAction`] names the first robot and element); on an error no robot
//! has moved.
//!
//! **Determinism.** Robot `i` of `reset(seed)` draws from `Rng::for_robot(seed, i)` and nothing
//! is shared between robots while stepping, so every output is bit-identical whatever the
//! number of threads, and equal to N single [`RobotEnv`]s with the same streams.
//!
//! **Episode ends** are not reset automatically (that is the vector env's job): a finished
//! robot repeats its final observation and flags with reward 0 until [`Batch::reset_mask`].
//!
//! ```
//! use env_core::batch::Batch;
//! use env_core::env::{EnvConfig, TerrainPreset, OBS_DIM};
//!
//! let n = 2;
//! let config = EnvConfig { terrain: TerrainPreset::Water, ..EnvConfig::default() };
//! let mut batch = Batch::new(config, n)?;
//! let mut obs = vec![0.0f32; n * OBS_DIM];
//! batch.reset(7, &mut obs)?;
//! let actions = [0.8f32, 1.0, 1.0, 0.0].repeat(n); // trot at 10.9 Hz
//! let (mut reward, mut terminated, mut truncated) = (vec![0.0; n], vec![false; n], vec![false; n]);
//! batch.step(&actions, &mut obs, &mut reward, &mut terminated, &mut truncated)?;
//! assert!(obs.iter().all(|v| v.is_finite()));
//! assert_eq!(batch.info(0).steps, 1);
//! # Ok::<(), env_core::ModelError>(())
//! ```

use crate::batch::parallel;
use crate::batch::BatchInfo;
use crate::drive::command::Command;
use crate::env::action::{command_of, ACTION_DIM};
use crate::env::{EnvConfig, RobotEnv, RobotState, StepInfo, OBS_DIM};
use crate::error::ModelError;
use crate::rng::Rng;

/// N robots sharing one configuration.
#[derive(Debug, Clone)]
pub struct Batch {
    env: RobotEnv,
    robots: Vec<RobotState>,
    /// Each robot's command of the step in progress (preallocated: stepping allocates nothing).
    commands: Vec<Command>,
}

fn check(name: &str, expected: usize, got: usize) -> Result<(), ModelError> {
    if expected == got {
        Ok(())
    } else {
        Err(ModelError::buffer(name, expected, got))
    }
}

/// Bytes per robot that a batch's caller holds beside it, an estimate with room to spare: the
/// [`BatchInfo`] columns (≈ 0.15 kB), the observation, action, reward and flag buffers and the
/// info as float64 arrays (≈ 0.5 kB), and the Python vector env's per-env seed and random
/// generator (≈ 1.5 kB measured).
pub const CALLER_BYTES_PER_ROBOT: usize = 4096;

impl Batch {
    /// `n` ≥ 1 robots of `config` (validated), reset with seed 0. Errors name `n` as the
    /// bindings do, `num_envs`; `n` robots must fit in [`crate::budget::MAX_REQUEST_BYTES`]
    /// (each its state, its command and [`CALLER_BYTES_PER_ROBOT`]), checked on the first
    /// robot before the others are allocated.
    pub fn new(config: EnvConfig, n: usize) -> Result<Self, ModelError> {
        if n == 0 {
            return Err(ModelError::option("num_envs", 0.0, "must be >= 1"));
        }
        let env = RobotEnv::new(config)?;
        let first = env.reset(Rng::for_robot(0, 0))?;
        let per_robot = first.bytes() + std::mem::size_of::<Command>() + CALLER_BYTES_PER_ROBOT;
        crate::budget::check("num_envs", n, n as f64 * per_robot as f64, || {
            format!(
                "{n} robots of {} each (state {}, with the caller's buffers)",
                crate::budget::shown(per_robot as f64),
                crate::budget::shown(first.bytes() as f64)
            )
        })?;
        let rest = (1..n).map(|i| env.reset(Rng::for_robot(0, i as u64)));
        let robots = std::iter::once(Ok(first)).chain(rest).collect::<Result<Vec<_>, _>>()?;
        Ok(Self { env, robots, commands: vec![Command::pronk(0.0); n] })
    }

    /// Number of robots.
    pub fn len(&self) -> usize {
        self.robots.len()
    }

    /// Always false (a batch has at least one robot).
    pub fn is_empty(&self) -> bool {
        self.robots.is_empty()
    }

    /// The single-robot environment every robot runs.
    pub fn env(&self) -> &RobotEnv {
        &self.env
    }

    /// Robot `i`'s state.
    pub fn robot(&self, i: usize) -> &RobotState {
        &self.robots[i]
    }

    /// Robot `i`'s last step (or reset) information.
    pub fn info(&self, i: usize) -> &StepInfo {
        &self.robots[i].info
    }

    /// Bytes of one robot's state: its record plus its track's heap storage (the largest over
    /// the batch).
    pub fn state_bytes_per_robot(&self) -> usize {
        self.robots.iter().map(RobotState::bytes).max().unwrap_or(0)
    }

    /// New episodes for every robot, robot `i` seeded from `(seed, i)`; writes all observations.
    pub fn reset(&mut self, seed: u64, obs_out: &mut [f32]) -> Result<(), ModelError> {
        check("obs_out", self.len() * OBS_DIM, obs_out.len())?;
        for (i, (robot, obs)) in self.robots.iter_mut().zip(obs_out.chunks_exact_mut(OBS_DIM)).enumerate() {
            robot.rng = Rng::for_robot(seed, i as u64);
            self.env.reset_in_place(robot)?;
            self.env.observe(robot, obs);
        }
        Ok(())
    }

    /// New episodes for the robots where `mask` is true, each continuing its own random stream;
    /// writes their observation rows and leaves the other rows of `obs_out` untouched.
    pub fn reset_mask(&mut self, mask: &[bool], obs_out: &mut [f32]) -> Result<(), ModelError> {
        check("mask", self.len(), mask.len())?;
        check("obs_out", self.len() * OBS_DIM, obs_out.len())?;
        for ((robot, obs), _) in
            self.robots.iter_mut().zip(obs_out.chunks_exact_mut(OBS_DIM)).zip(mask).filter(|(_, &m)| m)
        {
            self.env.reset_in_place(robot)?;
            self.env.observe(robot, obs);
        }
        Ok(())
    }

    /// New episodes for the robots where `mask` is true; robot `i` first restarts its random
    /// stream from `Rng::for_robot(s, 0)` when `seeds[i]` is `Some(s)` — the stream of a batch
    /// of one reset with seed `s`, so that robot `i` seeded `s + i` replays a single robot
    /// seeded `s + i` (Gymnasium's vector seeding) — and continues its own stream when `None`.
    /// Writes the reset robots' observation rows and leaves the other rows untouched.
    pub fn reset_seeded(
        &mut self,
        mask: &[bool],
        seeds: &[Option<u64>],
        obs_out: &mut [f32],
    ) -> Result<(), ModelError> {
        check("mask", self.len(), mask.len())?;
        check("seeds", self.len(), seeds.len())?;
        check("obs_out", self.len() * OBS_DIM, obs_out.len())?;
        let rows = self.robots.iter_mut().zip(obs_out.chunks_exact_mut(OBS_DIM)).zip(mask.iter().zip(seeds));
        for ((robot, obs), (_, seed)) in rows.filter(|(_, (&m, _))| m) {
            if let Some(seed) = *seed {
                robot.rng = Rng::for_robot(seed, 0);
            }
            self.env.reset_in_place(robot)?;
            self.env.observe(robot, obs);
        }
        Ok(())
    }

    /// Write every robot's current observation.
    pub fn observe(&self, obs_out: &mut [f32]) -> Result<(), ModelError> {
        check("obs_out", self.len() * OBS_DIM, obs_out.len())?;
        for (robot, obs) in self.robots.iter().zip(obs_out.chunks_exact_mut(OBS_DIM)) {
            self.env.observe(robot, obs);
        }
        Ok(())
    }

    /// One control step of every robot under `actions` (N × 4, row-major), writing the new
    /// observations (N × [`OBS_DIM`]), rewards, terminated and truncated flags (N each). The
    /// rest of each robot's outcome is in [`Batch::info`] / [`Batch::write_info`]. Allocation-free.
    pub fn step(
        &mut self,
        actions: &[f32],
        obs_out: &mut [f32],
        reward_out: &mut [f32],
        terminated_out: &mut [bool],
        truncated_out: &mut [bool],
    ) -> Result<(), ModelError> {
        let n = self.len();
        check("actions", n * ACTION_DIM, actions.len())?;
        check("obs_out", n * OBS_DIM, obs_out.len())?;
        check("reward_out", n, reward_out.len())?;
        check("terminated_out", n, terminated_out.len())?;
        check("truncated_out", n, truncated_out.len())?;
        // Every action is checked (and clipped) before any robot moves.
        for (robot, (a, command)) in actions.chunks_exact(ACTION_DIM).zip(&mut self.commands).enumerate() {
            *command = command_of(a, robot)?;
        }
        let (env, commands) = (&self.env, &self.commands);
        parallel::for_each_with_chunk(&mut self.robots, obs_out, OBS_DIM, |i, robot, obs| {
            env.advance(robot, &commands[i], obs);
        });
        for (i, robot) in self.robots.iter().enumerate() {
            reward_out[i] = robot.info.reward as f32;
            terminated_out[i] = robot.info.terminated();
            truncated_out[i] = robot.info.truncated();
        }
        Ok(())
    }

    /// Copy every robot's last step information into `info` (arrays of length N, checked).
    pub fn write_info(&self, info: &mut BatchInfo) -> Result<(), ModelError> {
        info.check_len(self.len())?;
        for (i, robot) in self.robots.iter().enumerate() {
            info.set(i, &robot.info);
        }
        Ok(())
    }
}
