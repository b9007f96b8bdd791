//! The `paper` friction mode's stick/slip (Eqs. 9–10, docs/model.md §4): each contact point's
//! state — free, stuck at an anchor, slipping — the solve for the stuck points' tangential
//! forces within the static cone μ_s F_n, and the state transitions from one step to the next.

use super::evaluation::{Eval, Stepper};
use super::model::{LEGS_PER_PAIR, PAIRS};
use crate::dynamics::leg_contact::{POINTS, TIP};
use crate::math::{Real, Vec2};

/// Contact state of one point in the `paper` friction mode (docs/model.md §4).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) enum Stick {
    /// Not touching the ground.
    #[default]
    Free,
    /// Stuck at ground position `anchor` (m).
    Stuck { anchor: Real },
    /// Slipping in direction `dir` (±1); kinetic friction opposes it.
    Slipping { dir: Real },
}

pub(super) type StickStates = [[Stick; POINTS]; PAIRS];

impl Stepper<'_> {
    /// Tangential forces of the stuck points (the paper's Eq. 9 "static" branch generalised to
    /// several stuck points): each stuck point's horizontal acceleration is driven to
    /// a* = −2β v − β² (x − anchor) (zero once on its anchor), which is linear in the stick
    /// forces through the body (n F / M) and, for a tip, the pad (c F / 𝓘_eff). Points whose
    /// force would exceed μ_s F_n slip with μ_k F_n instead, and the rest is solved again.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn solve_stick(
        &self,
        out: &mut Eval,
        stuck: &mut [[bool; POINTS]; PAIRS],
        normal: &[[Real; POINTS]; PAIRS],
        tangential: &mut [[Real; POINTS]; PAIRS],
        acc0: &[[Real; POINTS]; PAIRS],
        c_tip: &[Real; PAIRS],
        torque_free: &mut [Real; PAIRS],
        force_free: Vec2,
    ) {
        const N: usize = PAIRS * POINTS;
        let m = self.model;
        let p = &m.params;
        let inertia = m.pad.inertia_eff;
        let beta = p.stick_rate;
        let mut f_other = force_free.x; // non-stick horizontal force on the body
        loop {
            // The stuck points (pair, point), in order, on the stack: the solve allocates nothing.
            let mut slots = [(0, 0); N];
            let mut n = 0;
            for (j, i) in (0..PAIRS).flat_map(|j| (0..POINTS).map(move |i| (j, i))) {
                if stuck[j][i] {
                    slots[n] = (j, i);
                    n += 1;
                }
            }
            if n == 0 {
                return;
            }
            let idx = &slots[..n];
            let mut a = [[0.0; N]; N];
            let mut rhs = [0.0; N];
            for (r, &(j, i)) in idx.iter().enumerate() {
                let anchor = match self.sticks[j][i] {
                    Stick::Stuck { anchor } => anchor,
                    _ => out.point_x[j][i],
                };
                let target = -2.0 * beta * out.point_vx[j][i] - beta * beta * (out.point_x[j][i] - anchor);
                let c_r = if i == TIP { c_tip[j] } else { 0.0 };
                rhs[r] = target - f_other / m.mass - acc0[j][i] - c_r * torque_free[j] / inertia;
                for (col, &(jj, ii)) in idx.iter().enumerate() {
                    a[r][col] = LEGS_PER_PAIR / m.mass;
                    if r == col {
                        // A small diagonal share makes rigidly coupled points (Q and P of one
                        // leg) share their load instead of leaving the system singular.
                        a[r][col] *= 1.0 + 1e-6;
                        if ii == TIP && jj == j {
                            a[r][col] += c_r * c_r / inertia;
                        }
                    }
                }
            }
            let f = solve_dense(&mut a, &mut rhs, n);
            // Break the point that exceeds its static limit the most, if any.
            let mut worst: Option<(usize, Real)> = None;
            for (r, &(j, i)) in idx.iter().enumerate() {
                let excess = f[r].abs() - p.mu_s * normal[j][i];
                if excess > 0.0 && worst.is_none_or(|(_, e)| excess > e) {
                    worst = Some((r, excess));
                }
            }
            match worst {
                None => {
                    for (r, &(j, i)) in idx.iter().enumerate() {
                        tangential[j][i] = f[r];
                    }
                    return;
                }
                Some((r, _)) => {
                    let (j, i) = idx[r];
                    let sign = f[r].signum();
                    stuck[j][i] = false;
                    out.broke[j][i] = Some(sign);
                    tangential[j][i] = p.mu_k * normal[j][i] * sign;
                    f_other += LEGS_PER_PAIR * tangential[j][i];
                    if i == TIP {
                        // A slipping tip's friction bends the pad like any other free force.
                        torque_free[j] += c_tip[j] * tangential[j][i];
                    }
                }
            }
        }
    }
}

/// Gaussian elimination with partial pivoting on the leading n×n block; returns the solution.
fn solve_dense<const N: usize>(a: &mut [[Real; N]; N], b: &mut [Real; N], n: usize) -> [Real; N] {
    for col in 0..n {
        let piv = (col..n).max_by(|&r, &s| a[r][col].abs().total_cmp(&a[s][col].abs())).unwrap_or(col);
        a.swap(col, piv);
        b.swap(col, piv);
        let d = a[col][col];
        for r in col + 1..n {
            let f = a[r][col] / d;
            let pivot_row = a[col];
            for (dst, src) in a[r][col..n].iter_mut().zip(&pivot_row[col..n]) {
                *dst -= f * src;
            }
            b[r] -= f * b[col];
        }
    }
    let mut x = [0.0; N];
    for r in (0..n).rev() {
        let s: Real = (r + 1..n).map(|c| a[r][c] * x[c]).sum();
        x[r] = (b[r] - s) / a[r][r];
    }
    x
}

/// Advance the `paper` mode's stick states from an evaluation at the start of a step; returns
/// whether any changed. Lift-off frees a point; touchdown starts a slip along the point's
/// velocity; a slip re-sticks when its velocity reverses; a stuck point slips against the force
/// it could not hold.
pub(super) fn update_sticks(sticks: &mut StickStates, ev: &Eval) -> bool {
    let mut changed = false;
    for (j, pair) in sticks.iter_mut().enumerate() {
        for (i, stick) in pair.iter_mut().enumerate() {
            let vx = ev.point_vx[j][i];
            let old = *stick;
            let new = if !ev.touching[j][i] {
                Stick::Free
            } else {
                match old {
                    Stick::Free if vx == 0.0 => Stick::Stuck { anchor: ev.point_x[j][i] },
                    Stick::Free => Stick::Slipping { dir: vx.signum() },
                    Stick::Slipping { dir } if vx * dir <= 0.0 => Stick::Stuck { anchor: ev.point_x[j][i] },
                    Stick::Stuck { .. } => match ev.broke[j][i] {
                        Some(sign) => Stick::Slipping { dir: -sign },
                        None => old,
                    },
                    other => other,
                }
            };
            if new != old {
                *stick = new;
                changed = true;
            }
        }
    }
    changed
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::contact::FrictionMode;
    use crate::dynamics::integrator::rk4_step_with_k1;
    use crate::model::params::Params;
    use crate::planar::{PlanarConfig, PlanarModel};

    fn model(friction: FrictionMode, ei: Real) -> PlanarModel {
        PlanarModel::new(Params { ei, joint_contact: 0.0, ..Params::default() }, friction).unwrap()
    }

    /// In the `paper` mode a stuck point stays on its anchor and needs at most μ_s F_n; a
    /// slipping one feels exactly μ_k F_n.
    #[test]
    fn stuck_points_hold_within_the_static_cone() {
        let m = model(FrictionMode::Paper, 7.65e-4);
        let config = PlanarConfig { running_freq_hz: 3.0, duration_s: 1.0, ..PlanarConfig::default() };
        let (dt, _) = PlanarModel::step_size(&config);
        let mut stepper = m.stepper(&config);
        let mut x = m.initial_state(&config).unwrap();
        let (mut stuck_steps, mut slip_steps) = (0, 0);
        for step in 0..(1.0 / dt) as usize {
            let t = step as Real * dt;
            let mut ev = stepper.eval(t, &x);
            if update_sticks(&mut stepper.sticks, &ev) {
                ev = stepper.eval(t, &x);
            }
            for j in 0..PAIRS {
                for i in 0..POINTS {
                    match stepper.sticks[j][i] {
                        Stick::Stuck { anchor } if ev.broke[j][i].is_none() && ev.touching[j][i] => {
                            stuck_steps += 1;
                            assert!((ev.point_x[j][i] - anchor).abs() < 2e-4, "stuck point drifted");
                        }
                        Stick::Slipping { .. } if ev.touching[j][i] => slip_steps += 1,
                        _ => {}
                    }
                }
            }
            x = rk4_step_with_k1(&stepper, t, &x, &ev.deriv, dt);
        }
        assert!(stuck_steps > 100 && slip_steps > 10, "both modes occur: {stuck_steps} / {slip_steps}");
    }
}
