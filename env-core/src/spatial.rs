//! The spatial robot (docs/model.md §9): a 6-DoF rigid body carrying four legs whose cranks are driven
//! independently by DC gearmotors under the phase controller of [`crate::drive::motor`] (or
//! kinematically), a passive tail with its pad, and the open-frame body, on a [`Terrain`] of
//! ground and water that meet at beaches. Owns the state layout (body, pads, cranks, energy
//! accumulators), the equations of motion and one physics step; observations and rewards live
//! in [`crate::env`], batching in [`crate::batch`].
//!
//! Every leg is the planar model's leg — the same linkage, PRBM pad, contact law and water
//! forces — mounted in the body's sagittal (x–z) plane at its hip: crank axes at
//! x = hip_offset_x ± l6/2, y = ±w/2, z = −h_COM (docs/model.md §9.1). Forces act on the body at the
//! points where they arise; the leg's load torque on its crank is their virtual work at fixed
//! pad deflection (docs/model.md §9.2). The model's decisions, with their reasons:
//! - Friction is the regularised law in 3-D: F_t = −μ_k F_n tanh(|v_t|/v_s) v_t/|v_t| (the
//!   `paper` stick/slip mode is planar only).
//! - The pads are plates 2 r_f wide: their ground contacts at the tip T and pseudo-pivot Q sit at
//!   both edges, ± r_f across the leg plane, with half the stiffness each (`pad_edge_contact`;
//!   0 puts them on the plane, where a trot stands on a line and rolls about it).
//! - Water beyond Eq. 14 (docs/model.md §9.3): skin friction and edge drag on the pads moving in their
//!   plane, cross-flow drag on the wetted couplers and tail rod.
//! - The tail pad (docs/model.md §9.7) is a rigid disk of radius r_t at the rod's end, tilted along the
//!   rod: a point on the ground, and on water the footpads' stroke, cavity, seal and slap laws.
//! - The body (docs/model.md §9.4) is an open frame: its corners touch the ground; in the water 24 cells
//!   carry buoyancy of its solid volume and drag in six degrees of freedom; it has sunk when its
//!   top is `sink_depth` under.
//! - Ground/water edges are beaches (docs/model.md §9.5): under the water the bed descends at
//!   `shore_angle`; π/2 is a vertical bank.
//! - Locked mode (rotations and lateral motion frozen) with a trot and kinematic cranks is the
//!   planar model.

use crate::drive::motor::{DcDrive, MotorState, PhaseController};
use crate::drive::Command;
use crate::dynamics::contact::normal_force;
use crate::dynamics::integrator::{lawson_rk4_step_with_k1, OdeSystem};
use crate::dynamics::water::{Cavity, Water};
use crate::error::ModelError;
use crate::math::{cross, perp, rotate, tanh, Mat3, Quat, Real, Vec2, Vec3};
use crate::model::linkage::{Linkage, LinkageTable};
use crate::model::pad::Pad;
use crate::model::params::Params;
use crate::model::terrain::{Surface, Terrain};
use nalgebra::UnitQuaternion;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// Legs, in the order FL, FR, HL, HR (front/hind, left/right).
pub const LEGS: usize = 4;
/// Leg names in state order.
pub const LEG_NAMES: [&str; LEGS] = ["FL", "FR", "HL", "HR"];
/// Pads with a cavity state: the four feet and the tail.
pub const PADS: usize = LEGS + 1;
/// State length: position (3), orientation quaternion [i, j, k, w] (4), world linear velocity
/// (3), body angular velocity (3), pad deflections θ_t (4) and rates θ̇_t (4), crank angles ψ
/// (4) and speeds ψ̇ (4), and the energy accumulators (5, see [`idx::ENERGY`]).
pub const STATE_LEN: usize = 34;

/// Speed (m/s) beyond which a robot's state counts as diverged although finite.
pub const MAX_SPEED: Real = 50.0;
/// Angular speed (rad/s) beyond which a robot's state counts as diverged although finite.
pub const MAX_SPIN: Real = 2000.0;

/// Offsets into the state vector.
pub mod idx {
    /// Position (m), world.
    pub const POS: usize = 0;
    /// Orientation quaternion [i, j, k, w].
    pub const QUAT: usize = 3;
    /// Linear velocity (m/s), world.
    pub const VEL: usize = 7;
    /// Angular velocity (rad/s), body frame.
    pub const OMEGA: usize = 10;
    /// Pad deflections θ_t (rad).
    pub const THETA: usize = 13;
    /// Pad deflection rates θ̇_t (rad/s).
    pub const DTHETA: usize = 17;
    /// Crank progress angles ψ (rad, unwrapped), FL, FR, HL, HR.
    pub const PSI: usize = 21;
    /// Crank speeds ψ̇ (rad/s).
    pub const DPSI: usize = 25;
    /// Energy accumulators since the start (J), integrated with the rest of the state:
    /// `ENERGY + 0` electrical energy Σ∫V i dt (signed: regeneration counts negative),
    /// `+ 1` energy drawn from the supply ∫max(Σ V i, 0) dt (what the reward and the cost of
    /// transport use), `+ 2` mechanical work on the legs Σ∫τ_load ψ̇ dt, `+ 3` copper loss
    /// Σ∫i² R dt, `+ 4` gear, viscous and Coulomb losses. Their balance:
    /// `[0] = [2] + [3] + [4] + Δ(½ J Σψ̇²)`. Kinematic cranks have no motor: `[0]` and `[2]`
    /// are the mechanical work, `[1]` ∫Σ|τ_load ψ̇| dt, the losses 0.
    pub const ENERGY: usize = 29;
    /// Number of energy accumulators.
    pub const ENERGY_LEN: usize = 5;
}

/// Switches of the spatial model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpatialOptions {
    /// Freeze rotations and lateral motion (the planar model's degrees of freedom).
    pub locked: bool,
    /// Include the passive tail.
    pub tail: bool,
    /// Let the body box touch the ground.
    pub body_contact: bool,
    /// Drive the cranks kinematically (the paper's assumption: they follow the reference
    /// whatever the legs push against) instead of by the DC gearmotors (docs/model.md §9.2).
    pub kinematic_cranks: bool,
}

impl Default for SpatialOptions {
    fn default() -> Self {
        Self { locked: false, tail: true, body_contact: true, kinematic_cranks: false }
    }
}

/// The full state of one robot: the continuous state (body, pads, cranks, energies), the
/// reference phase and the cavity state of each pad.
#[derive(Debug, Clone, PartialEq)]
pub struct SpatialState {
    /// Continuous state (see [`idx`]).
    pub x: [Real; STATE_LEN],
    /// Reference phase of the controller (rad).
    pub ref_phase: Real,
    /// Cavity state of the four pads and the tail pad.
    pub cavities: [Cavity; PADS],
    /// Time (s).
    pub t: Real,
}

impl SpatialState {
    /// COM position (m).
    pub fn position(&self) -> Vec3 {
        Vec3::new(self.x[0], self.x[1], self.x[2])
    }
    /// Linear velocity, world (m/s).
    pub fn velocity(&self) -> Vec3 {
        Vec3::new(self.x[7], self.x[8], self.x[9])
    }
    /// Angular velocity, body frame (rad/s).
    pub fn omega(&self) -> Vec3 {
        Vec3::new(self.x[10], self.x[11], self.x[12])
    }
    /// Orientation.
    pub fn orientation(&self) -> UnitQuaternion<Real> {
        UnitQuaternion::from_quaternion(Quat::new(self.x[6], self.x[3], self.x[4], self.x[5]))
    }
    /// Crank progress angle ψ of `leg` (rad, unwrapped).
    pub fn crank_angle(&self, leg: usize) -> Real {
        self.x[idx::PSI + leg]
    }
    /// Crank speed ψ̇ of `leg` (rad/s).
    pub fn crank_speed(&self, leg: usize) -> Real {
        self.x[idx::DPSI + leg]
    }
    /// Set every crank's speed ψ̇ (rad/s), e.g. 0 for a start with the cranks still.
    pub fn set_crank_speeds(&mut self, speed: Real) {
        self.x[idx::DPSI..idx::DPSI + LEGS].fill(speed);
    }
    /// Energy drawn from the supply since the start (J) (see [`idx::ENERGY`]).
    pub fn energy_drawn(&self) -> Real {
        self.x[idx::ENERGY + 1]
    }
}

/// What one physics step reports, evaluated at its start.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepReport {
    /// Per leg: touching the ground or wet.
    pub contact: [bool; LEGS],
    /// Per leg: vertical (world z) ground reaction on its pad and joints (N).
    pub ground_force: [Real; LEGS],
    /// Per leg: the surface under its foot joint.
    pub surface: [Option<Surface>; LEGS],
    /// Per motor: torque the leg needs at the crank τ_load (N m), by virtual work from the leg
    /// forces.
    pub load_torque: [Real; LEGS],
    /// Per motor: mechanical power into the leg τ_load ψ̇ (W).
    pub mech_power: [Real; LEGS],
    /// Per motor: torque the drive gives the crank (N m) (kinematic cranks: τ_load + J ψ̈ with
    /// J = 0, i.e. τ_load).
    pub torque: [Real; LEGS],
    /// Per motor: terminal voltage (V) (kinematic cranks: 0).
    pub voltage: [Real; LEGS],
    /// Per motor: armature current (A) (kinematic cranks: 0).
    pub current: [Real; LEGS],
    /// Per motor: crank speed ψ̇ (rad/s).
    pub speed: [Real; LEGS],
    /// Per motor: electrical power V i (W) (kinematic cranks: the mechanical power).
    pub power: [Real; LEGS],
    /// Depth of the body box's lowest corner below the water surface (m; 0 over ground or
    /// above the water).
    pub body_depth: Real,
    /// The body's highest point is more than `sink_depth` under water (docs/model.md §9.4): the robot
    /// has sunk.
    pub sunk: bool,
    /// Vertical water force on legs and tail (N).
    pub lift: Real,
}

/// The spatial robot: parameters and everything derived from them (immutable while stepping).
#[derive(Debug, Clone)]
pub struct SpatialModel {
    params: Params,
    linkage: Linkage,
    /// The linkage tabulated (shared between models with the same legs).
    table: LinkageTable,
    pad: Pad,
    water: Water,
    controller: PhaseController,
    drive: DcDrive,
    options: SpatialOptions,
    mass: Real,
    inertia: Vec3,
    hips: [Vec3; LEGS],
    tail_tip: Vec3,
    tail_root: Vec3,
    tail_normal: Vec3,
    tail_area: Real,
    corners: [Vec3; 8],
    /// The body box's centre and half extents (body frame, m).
    box_centre: Vec3,
    box_half: Vec3,
    /// sin/cos of the angle from the pad to the coupler (u = e(φ) turned by it).
    mount_sc: (Real, Real),
    /// sin/cos of the beach angle.
    shore_sc: (Real, Real),
    /// Its slope tan α (∞ for a vertical bank).
    shore_slope: Real,
    /// The coupler's length from the foot joint P past the crank pin to the rocker pin (m).
    rod_len: Real,
    /// The open frame's sample points: (body point, volume share (m³), projected area shares
    /// along body x, y, z (m²)).
    body_points: [(Vec3, Real, Vec3); BODY_POINTS],
    /// Height of the body slab each sample point stands for (m).
    body_slab: Real,
}

/// A leg's contact points lie within this distance of its foot joint P along world x (m): the
/// pad (40 mm) and its edges (± 20 mm across, whatever the heading), with a margin.
const REACH_X: Real = 0.15;
/// ... and no lower than this below its crank axis (m): P is at most 83 mm from the axis, the
/// pad reaches 40 mm beyond it, its edges 20 mm across.
const REACH_DOWN: Real = 0.15;

/// Sample points of the open-frame body: a 4 × 3 × 2 grid over the box (docs/model.md §9.4).
const BODY_GRID: [usize; 3] = [4, 3, 2];
const BODY_POINTS: usize = BODY_GRID[0] * BODY_GRID[1] * BODY_GRID[2];

/// The part of a straight rod below the surface, given the heights of its ends `h0`, `h1` (m)
/// and its `length`: (distance of the wetted part's middle from the first end, wetted length),
/// `None` when dry.
#[inline]
fn wetted_span(h0: Real, h1: Real, length: Real) -> Option<(Real, Real)> {
    match (h0 < 0.0, h1 < 0.0) {
        (false, false) => None,
        (true, true) => Some((0.5 * length, length)),
        (true, false) => {
            let cut = length * h0 / (h0 - h1);
            Some((0.5 * cut, cut))
        }
        (false, true) => {
            let cut = length * h0 / (h0 - h1);
            Some((0.5 * (cut + length), length - cut))
        }
    }
}

/// The equations of motion within one step: each crank's drive is held over the step — the
/// motor voltage (V) the controller set, or the kinematic crank's planned acceleration (rad/s²).
struct Stage<'a> {
    model: &'a SpatialModel,
    terrain: &'a Terrain,
    drive: [Real; LEGS],
    cavities: [Cavity; PADS],
    /// Leave the pads' linear spring–damper out of the derivative (the step applies its exact
    /// flow: Lawson RK4); `false` gives the whole derivative.
    split: bool,
}

/// Evaluation output: derivative, and the report and wetness for the step's start.
struct Eval {
    deriv: [Real; STATE_LEN],
    report: StepReport,
    wet: [bool; PADS],
}

impl Default for Eval {
    fn default() -> Self {
        Self { deriv: [0.0; STATE_LEN], report: StepReport::default(), wet: [false; PADS] }
    }
}

impl OdeSystem<STATE_LEN> for Stage<'_> {
    fn derivative(&self, t: Real, x: &[Real; STATE_LEN]) -> [Real; STATE_LEN] {
        // The inner stages need no report (crank torques, lift, contact flags).
        self.eval_with::<(), false>(t, x, &mut ()).deriv
    }
}

/// What part of the robot a force of [`SpatialModel::applied_forces`] acts on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ForceSite {
    /// Leg `i` (FL, FR, HL, HR): its pad and foot joint.
    Leg(usize),
    /// The tail pad.
    Tail,
    /// The body box (corner contacts, or buoyancy and drag at the COM).
    Body,
}

/// One force on the robot at one point, as the equations of motion apply it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AppliedForce {
    /// Where it acts.
    pub site: ForceSite,
    /// The surface it comes from.
    pub surface: Surface,
    /// Point of application, world (m).
    pub point: Vec3,
    /// Force, world (N).
    pub force: Vec3,
}

/// Receives each force of an evaluation: nothing while stepping (`()`, compiled away), a list
/// for [`SpatialModel::applied_forces`].
trait ForceSink {
    /// Whether it keeps the forces (evaluations that sum a pad's samples in closed form still hand
    /// each one to a sink that does).
    const RECORDS: bool;
    /// Force `f_b` at body point `r_b`, both in the frame of a body at `pos` turned by `rot`.
    fn push(&mut self, site: ForceSite, surface: Surface, pos: Vec3, rot: &Mat3, r_b: Vec3, f_b: Vec3);
}

impl ForceSink for () {
    const RECORDS: bool = false;
    #[inline(always)]
    fn push(&mut self, _: ForceSite, _: Surface, _: Vec3, _: &Mat3, _: Vec3, _: Vec3) {}
}

impl ForceSink for Vec<AppliedForce> {
    const RECORDS: bool = true;
    fn push(&mut self, site: ForceSite, surface: Surface, pos: Vec3, rot: &Mat3, r_b: Vec3, f_b: Vec3) {
        if f_b != Vec3::zeros() {
            self.push(AppliedForce { site, surface, point: pos + rot * r_b, force: rot * f_b });
        }
    }
}

/// Leg-plane (x forward, y up) vector to the body frame at lateral offset `y`.
#[inline]
fn body_of(v: Vec2, y: Real) -> Vec3 {
    Vec3::new(v.x, y, v.y)
}

impl Stage<'_> {
    /// Ground force on a point at world `p` moving at `v` (regularised friction in 3-D): the
    /// level ground, the beach under the water next to it (docs/model.md §9.5) or, when the shore is
    /// vertical, the bank's face.
    #[inline]
    fn ground_force(&self, p: Vec3, v: Vec3, stiffness: Real) -> Vec3 {
        let par = &self.model.params;
        let depth = -p.z;
        if depth <= 0.0 {
            return Vec3::zeros();
        }
        let (sin, cos) = self.model.shore_sc;
        let vertical = cos <= 1e-9;
        let (normal, penetration) = match self.terrain.locate(p.x) {
            // The beach: the bed descends from the shoreline (`out` leads from the water into the
            // ground) at the shore angle; a vertical bank has deep water up to its face.
            (Surface::Water, edge) => {
                let Some((dist, out)) = edge.filter(|_| !vertical) else { return Vec3::zeros() };
                let bed = -dist * sin / cos;
                if p.z >= bed {
                    return Vec3::zeros();
                }
                (Vec3::new(-out * sin, 0.0, cos), (bed - p.z) * cos)
            }
            // Next to water a vertical bank's face: a point below the surface that is closer to
            // the face than to the top is pushed out through the face (a foot that runs from the
            // water into the bank meets a wall, not a floor it is already deep in).
            (Surface::Ground, Some((dist, out))) if vertical && dist < depth => {
                (Vec3::new(out, 0.0, 0.0), dist)
            }
            (Surface::Ground, _) => (Vec3::z(), depth),
        };
        let v_n = v.dot(&normal);
        let f_n = normal_force(penetration, v_n, stiffness, par.contact_b);
        if f_n <= 0.0 {
            return Vec3::zeros();
        }
        let v_t = v - normal * v_n;
        let speed = v_t.norm();
        let f_t = if speed > 0.0 { -par.mu_k * f_n * tanh(speed / par.v_s) / speed } else { 0.0 };
        normal * f_n + v_t * f_t
    }

    #[inline]
    fn eval(&self, t: Real, x: &[Real; STATE_LEN]) -> Eval {
        self.eval_with::<(), true>(t, x, &mut ())
    }

    /// The derivative at (`t`, `x`), handing every force to `sink`.
    /// Without `REPORT` the report (crank torques, lift, contacts, surfaces) is left empty.
    fn eval_with<S: ForceSink, const REPORT: bool>(
        &self,
        t: Real,
        x: &[Real; STATE_LEN],
        sink: &mut S,
    ) -> Eval {
        let m = self.model;
        let par = &m.params;
        let pad = &m.pad;
        let pos = Vec3::new(x[0], x[1], x[2]);
        let vel = Vec3::new(x[7], x[8], x[9]);
        let omega = Vec3::new(x[10], x[11], x[12]);
        let q = UnitQuaternion::from_quaternion(Quat::new(x[6], x[3], x[4], x[5]));
        let rot = q.to_rotation_matrix().into_inner();
        let rot_t = rot.transpose();
        let g_body = rot_t * Vec3::new(0.0, 0.0, -par.gravity);
        // Forces are summed in the body frame; points move with body-frame velocity
        // v_b = Rᵀ v + ω × r_b + v_rel. Rows of R give a body vector's world x and z.
        let vel_b = rot_t * vel;
        let row_x = Vec3::new(rot[(0, 0)], rot[(0, 1)], rot[(0, 2)]);
        let row_z = Vec3::new(rot[(2, 0)], rot[(2, 1)], rot[(2, 2)]);
        let height = |r_b: Vec3| pos.z + row_z.dot(&r_b);
        let world_x = |r_b: Vec3| pos.x + row_x.dot(&r_b);
        let point_vel = |r_b: Vec3, v_rel_b: Vec3| vel_b + omega.cross(&r_b) + v_rel_b;

        let mut out = Eval::default();
        let mut force = Vec3::zeros(); // body frame
        let mut torque = Vec3::zeros(); // body frame, about the COM
        let apply = |sink: &mut S,
                     at: (ForceSite, Surface),
                     f_b: Vec3,
                     r_b: Vec3,
                     force: &mut Vec3,
                     torque: &mut Vec3| {
            *force += f_b;
            *torque += r_b.cross(&f_b);
            sink.push(at.0, at.1, pos, &rot, r_b, f_b);
        };
        // Ground force on a body point (regularised friction needs the world velocity).
        let ground = |r_b: Vec3, v_b: Vec3, stiffness: Real| {
            // The contact needs the point's world x and height only.
            let p_w = Vec3::new(world_x(r_b), 0.0, height(r_b));
            rot_t * self.ground_force(p_w, rot * v_b, stiffness)
        };

        let has_ground = self.terrain.segments().iter().any(|seg| seg.surface == Surface::Ground);
        let (mut electrical, mut drawn_abs) = (0.0, 0.0);
        for leg in 0..LEGS {
            let dpsi = x[idx::DPSI + leg];
            let k = m.table.motion(-x[idx::PSI + leg]);
            let hip = m.hips[leg];
            let (theta, dtheta) = (x[idx::THETA + leg], x[idx::DTHETA + leg]);
            // dθ2/dt = −ψ̇.
            let dphi = -dpsi * k.dphi;
            // e(φ) and e(φ + θ_t) and their perpendiculars, one sin/cos per leg.
            let e0 = k.e;
            let e1 = rotate(e0, theta.sin_cos());
            let (n0, n1) = (perp(e0), perp(e1));
            let pts = pad.points_dir(k.p, -k.dp * dpsi, e0, dphi, e1, dtheta);
            // ∂r/∂θ2 at fixed θ_t: the virtual displacements for the crank torque.
            let jac = pad.points_dir(k.p, k.dp, e0, k.dphi, e1, 0.0);
            let to_body = |p2: Vec2| hip + body_of(p2, 0.0);
            let (surface, edge) = self.terrain.locate(world_x(to_body(pts.p.0)));
            if REPORT {
                out.report.surface[leg] = Some(surface);
            }
            let mut f_tip_leg = Vec2::zeros(); // on the tip, leg plane (x, up)
            let mut extra_pad_torque = 0.0;
            let mut crank_torque = 0.0;
            // Ground contact is evaluated at each point's own x (zero over water), so a pad that
            // reaches across a bank meets it; water acts on the samples over water of a leg whose
            // foot joint is over water.
            // Over water far from any shore no point of the leg can reach the bed: skip them.
            let bed_out_of_reach = surface == Surface::Water
                && edge.is_none_or(|(dist, _)| {
                    let bed = if dist > REACH_X { -(dist - REACH_X) * m.shore_slope } else { 0.0 };
                    bed < height(hip) - REACH_DOWN
                });
            if has_ground && !bed_out_of_reach {
                // (point, ∂r/∂θ2, stiffness, lateral offsets): T and Q on the pad's two edges with
                // half the stiffness each (on the leg plane when the edge is 0), P on the plane.
                let edge = par.pad_edge_contact * par.r_f;
                let on_pad: &[Real] = if edge > 0.0 { &[-edge, edge] } else { &[0.0] };
                let share = 1.0 / on_pad.len() as Real;
                let a_joint = par.contact_a * par.joint_contact;
                let points = [
                    (pts.t, jac.t.1, share * par.contact_a, on_pad),
                    (pts.q, jac.q.1, share * a_joint, on_pad),
                    (pts.p, jac.p.1, a_joint, &[0.0][..]),
                ];
                for (i, &((p2, v2), j2, stiffness, offsets)) in points.iter().enumerate() {
                    for &y in offsets {
                        let r_b = to_body(p2) + Vec3::new(0.0, y, 0.0);
                        if height(r_b) >= 0.0 {
                            continue; // above the surface: no ground force
                        }
                        let f_b = ground(r_b, point_vel(r_b, body_of(v2, 0.0)), stiffness);
                        if REPORT {
                            let up = row_z.dot(&f_b);
                            out.report.contact[leg] |= up > 0.0;
                            out.report.ground_force[leg] += up;
                        }
                        apply(sink, (ForceSite::Leg(leg), surface), f_b, r_b, &mut force, &mut torque);
                        let f2 = Vec2::new(f_b.x, f_b.z);
                        crank_torque += f2.dot(&j2);
                        if i == 0 {
                            f_tip_leg += f2;
                        }
                    }
                }
            }
            // The pad is two straight pieces P–Q–T: it is dry if its three corners are.
            let dry = || [pts.p.0, pts.q.0, pts.t.0].iter().all(|&c| height(to_body(c)) >= 0.0);
            if surface == Surface::Water && !dry() {
                let water = &m.water;
                let open = self.cavities[leg].is_open_at(t, water.t_seal);
                let (q2, vq2) = pts.q;
                let (p2, vp2) = pts.p;
                let (w0, w1) = (n0 * dphi, n1 * (dphi + dtheta));
                let (j0, j1) = (n0 * k.dphi, n1 * k.dphi);
                let mut deepest: Real = 0.0;
                // Each straight piece (the stub P→Q and the link Q→T) in closed form: along it,
                // position, velocity, depth and normal speed are linear in the distance s from
                // its start, and its normal is fixed, so each sample costs a few multiply-adds;
                // the force, moments and virtual work are sums of Σ push and Σ push s. The
                // wetted area and its first moment (Σ dA s) place the in-plane drag
                // (docs/model.md §9.3), applied once per pad at the wetted part's centroid.
                let (mut wet_stub, mut wet_link) = ((0.0, 0.0), (0.0, 0.0));
                // Far from an edge of P's water segment the whole pad is over water: no
                // per-sample surface look-up.
                let uniform = edge.is_none_or(|(dist, _)| dist > REACH_X);
                for (is_stub, (o2, vo2), e2, w2, n2) in
                    [(true, pts.p, e0, w0, n0), (false, pts.q, e1, w1, n1)]
                {
                    let (r0, e_b, n_b) = (to_body(o2), body_of(e2, 0.0), body_of(n2, 0.0));
                    let v0 = point_vel(r0, body_of(vo2, 0.0));
                    let dv = omega.cross(&e_b) + body_of(w2, 0.0);
                    let (h0, dh) = (height(r0), row_z.dot(&e_b));
                    let (x0, dx) = (world_x(r0), row_x.dot(&e_b));
                    let (u0, du) = (v0.dot(&n_b), dv.dot(&n_b));
                    let (up0, dup) = (row_z.dot(&v0), row_z.dot(&dv));
                    let (mut p0, mut p1) = (0.0, 0.0);
                    let part = if is_stub { &mut wet_stub } else { &mut wet_link };
                    let (samples, offset) = if is_stub {
                        (&water.samples()[..water.stub_samples()], 0.0)
                    } else {
                        (&water.samples()[water.stub_samples()..], water.stub())
                    };
                    for &(along, area) in samples {
                        let s = along - offset;
                        let depth = -(h0 + s * dh);
                        if depth <= 0.0
                            || (!uniform && self.terrain.surface_at(x0 + s * dx) != Surface::Water)
                        {
                            continue; // a dry sample
                        }
                        deepest = deepest.max(depth);
                        let push = water.sample_push(depth, u0 + s * du, up0 + s * dup, area, open);
                        p0 += push;
                        p1 += push * s;
                        part.0 += area;
                        part.1 += area * s;
                        if S::RECORDS {
                            sink.push(ForceSite::Leg(leg), surface, pos, &rot, r0 + e_b * s, n_b * push);
                        }
                    }
                    if part.0 <= 0.0 {
                        continue;
                    }
                    out.wet[leg] = true;
                    // Σ over the samples of n push at r0 + e s.
                    let f_b = n_b * p0;
                    force += f_b;
                    torque += r0.cross(&f_b) + e_b.cross(&(n_b * p1));
                    // Virtual work: ∂r/∂θ2 = j + dj s along the piece.
                    let (j, dj) = if is_stub { (k.dp, j0) } else { (jac.q.1, j1) };
                    crank_torque += p0 * n2.dot(&j) + p1 * n2.dot(&dj);
                    if !is_stub {
                        // The link's samples bend the pad: Σ (e1 s) × (n1 push).
                        extra_pad_torque += p1 * cross(e1, n1);
                    }
                    if REPORT {
                        out.report.lift += row_z.dot(&f_b);
                    }
                }
                let wet_area = wet_stub.0 + wet_link.0;
                if wet_area > 0.0 {
                    // In its own plane (edge-on, sideways): skin friction and edge drag on the
                    // wetted part at its mean in-plane velocity, on one wetted face while the
                    // cavity is open, two once sealed. Along the pad, so it does not bend it.
                    // A straight piece from `origin` (point, velocity) along `e`, its points
                    // turning at `w` per metre, normal `n`, ∂r/∂θ2 = `j` + `dj` s.
                    let centroid = |(a, moment): (Real, Real), origin: (Vec2, Vec2), e, w, n, j, dj| {
                        if a <= 0.0 {
                            return (Vec3::zeros(), Vec3::zeros(), Vec2::zeros());
                        }
                        let s = moment / a;
                        let r_b = to_body(origin.0 + e * s);
                        let v_b = point_vel(r_b, body_of(origin.1 + w * s, 0.0));
                        let n_b = body_of(n, 0.0);
                        let weight = a / wet_area;
                        ((v_b - n_b * v_b.dot(&n_b)) * weight, r_b * weight, (j + dj * s) * weight)
                    };
                    let (vs, rs, js) = centroid(wet_stub, pts.p, e0, w0, n0, k.dp, j0);
                    let (vl, rl, jl) = centroid(wet_link, pts.q, e1, w1, n1, jac.q.1, j1);
                    let (v_t, r_b) = (vs + vl, rs + rl);
                    let faces = if open { 1.0 } else { 2.0 };
                    let f_b = water.in_plane_drag(v_t, v_t.norm(), wet_area, wet_area / water.area, faces);
                    apply(sink, (ForceSite::Leg(leg), surface), f_b, r_b, &mut force, &mut torque);
                    crank_torque += Vec2::new(f_b.x, f_b.z).dot(&(js + jl));
                    if REPORT {
                        out.report.lift += row_z.dot(&f_b);
                    }
                }
                if out.wet[leg] && open && deepest < 0.5 * water.r_f() {
                    let centre = 0.5 * pad.gamma * pad.r_l;
                    let r_b = to_body(q2 + e1 * centre);
                    let v_b = point_vel(r_b, body_of(vq2 + w1 * centre, 0.0));
                    let n_b = body_of(n1, 0.0);
                    let push = water.slap_push(v_b.dot(&n_b));
                    let f_b = n_b * push;
                    apply(sink, (ForceSite::Leg(leg), surface), f_b, r_b, &mut force, &mut torque);
                    let f2 = n1 * push;
                    crank_torque += f2.dot(&(jac.q.1 + j1 * centre));
                    if REPORT {
                        out.report.lift += row_z.dot(&f_b);
                    }
                    extra_pad_torque += cross(e1 * centre, f2);
                }
                // The leg's coupler, from P up along u (docs/model.md §9.3): cross-flow drag on what is
                // below the surface.
                let u = rotate(e0, m.mount_sc);
                let (h0, h1) = (height(to_body(p2)), height(to_body(p2 + u * m.rod_len)));
                if let Some((s_mid, wetted)) = wetted_span(h0, h1, m.rod_len) {
                    let r_b = to_body(p2 + u * s_mid);
                    if self.terrain.surface_at(world_x(r_b)) == Surface::Water {
                        let v_b = point_vel(r_b, body_of(vp2 + perp(u) * (s_mid * dphi), 0.0));
                        let axis = body_of(u, 0.0);
                        let v_perp = v_b - axis * v_b.dot(&axis);
                        let f_b = water.rod_drag(v_perp, v_perp.norm(), wetted);
                        apply(sink, (ForceSite::Leg(leg), surface), f_b, r_b, &mut force, &mut torque);
                        crank_torque += Vec2::new(f_b.x, f_b.z).dot(&(k.dp + perp(u) * (s_mid * k.dphi)));
                        if REPORT {
                            out.report.lift += row_z.dot(&f_b);
                        }
                    }
                }
                if REPORT {
                    out.report.contact[leg] |= out.wet[leg];
                }
            }
            // Pad equation (Eq. 11, docs/model.md §3) in the leg plane, with gravity in the body frame.
            let e = e1;
            let weight = pad.gamma * par.pad_mass * par.r_c * cross(e, Vec2::new(g_body.x, g_body.z));
            let moment = -pad.k_t * theta - pad.k_d * dtheta
                + pad.gamma * pad.r_l * cross(e, f_tip_leg)
                + extra_pad_torque
                + weight
                + pad.fold_torque(theta, dtheta);
            if self.split {
                out.deriv[idx::DTHETA + leg] =
                    (moment + pad.k_t * theta + pad.k_d * dtheta) / pad.inertia_eff;
            } else {
                out.deriv[idx::THETA + leg] = dtheta;
                out.deriv[idx::DTHETA + leg] = moment / pad.inertia_eff;
            }
            // The crank (docs/model.md §9.2): its drive against the leg's load torque.
            let mech = crank_torque * dpsi;
            let (accel, motor) = if m.options.kinematic_cranks {
                let accel = self.drive[leg];
                (accel, MotorState { torque: crank_torque, electrical_power: mech, ..MotorState::default() })
            } else {
                let motor = m.drive.respond(self.drive[leg], dpsi, crank_torque);
                (motor.accel, motor)
            };
            out.deriv[idx::PSI + leg] = dpsi;
            out.deriv[idx::DPSI + leg] = accel;
            electrical += motor.electrical_power;
            drawn_abs += mech.abs();
            out.deriv[idx::ENERGY + 2] += mech;
            out.deriv[idx::ENERGY + 3] += motor.copper_loss;
            out.deriv[idx::ENERGY + 4] += motor.friction_loss;
            if REPORT {
                out.report.load_torque[leg] = crank_torque;
                out.report.mech_power[leg] = mech;
                out.report.torque[leg] = motor.torque;
                out.report.voltage[leg] = motor.voltage;
                out.report.current[leg] = motor.current;
                out.report.speed[leg] = dpsi;
                out.report.power[leg] = motor.electrical_power;
            }
        }
        out.deriv[idx::ENERGY] = electrical;
        out.deriv[idx::ENERGY + 1] = if m.options.kinematic_cranks { drawn_abs } else { electrical.max(0.0) };

        if m.options.tail {
            let r_b = m.tail_tip;
            let depth = -height(r_b);
            let over_water = self.terrain.surface_at(world_x(r_b)) == Surface::Water;
            if depth > 0.0 {
                let v_b = point_vel(r_b, Vec3::zeros());
                let f_b = ground(r_b, v_b, par.contact_a);
                apply(sink, (ForceSite::Tail, Surface::Ground), f_b, r_b, &mut force, &mut torque);
                if over_water {
                    // The tail pad: a disk fixed to the tail, tilted along it (normal
                    // `tail_normal`, so forward motion strikes its lower face), under the
                    // footpads' laws (docs/model.md §9.7).
                    out.wet[LEGS] = true;
                    let water = &m.water;
                    let open = self.cavities[LEGS].is_open_at(t, water.t_seal_tail);
                    let n_b = m.tail_normal;
                    let u_n = v_b.dot(&n_b);
                    let mut push = water.sample_push(depth, u_n, row_z.dot(&v_b), m.tail_area, open);
                    if open && depth < 0.5 * par.r_t {
                        push += water.slap_push(u_n) * (par.r_t / par.r_f).powi(2);
                    }
                    let v_t = v_b - n_b * u_n;
                    let faces = if open { 1.0 } else { 2.0 };
                    let f_b = n_b * push + water.tail_in_plane_drag(v_t, v_t.norm(), m.tail_area, faces);
                    if REPORT {
                        out.report.lift += row_z.dot(&f_b);
                    }
                    apply(sink, (ForceSite::Tail, Surface::Water), f_b, r_b, &mut force, &mut torque);
                }
            }
            // The tail rod, from the body's rear to the pad (docs/model.md §9.3).
            let root = m.tail_root;
            if let Some((s_mid, wetted)) = wetted_span(height(root), -depth, 1.0) {
                let r_b = root + (r_b - root) * s_mid;
                if self.terrain.surface_at(world_x(r_b)) == Surface::Water {
                    let axis = (m.tail_tip - root) / par.l_t;
                    let v_b = point_vel(r_b, Vec3::zeros());
                    let v_perp = v_b - axis * v_b.dot(&axis);
                    let f_b = m.water.rod_drag(v_perp, v_perp.norm(), wetted * par.l_t);
                    if REPORT {
                        out.report.lift += row_z.dot(&f_b);
                    }
                    apply(sink, (ForceSite::Tail, Surface::Water), f_b, r_b, &mut force, &mut torque);
                }
            }
        }

        // The body box: its corners on the ground (or on a beach under the water), and the open
        // frame's buoyancy and drag where it is under water (docs/model.md §9.4).
        // The box's highest and lowest points: its centre's height ± Σ |R₂ᵢ| half-extentᵢ.
        let reach = row_z.abs().dot(&m.box_half);
        let centre = height(m.box_centre);
        let (top, bottom) = (centre + reach, centre - reach);
        if bottom < 0.0 && m.options.body_contact && has_ground {
            for &r_b in &m.corners {
                if height(r_b) < 0.0 {
                    let f_b = ground(r_b, point_vel(r_b, Vec3::zeros()), par.contact_a);
                    apply(sink, (ForceSite::Body, Surface::Ground), f_b, r_b, &mut force, &mut torque);
                }
            }
        }
        if bottom < 0.0 && self.terrain.has_water() {
            let slab = m.body_slab;
            for &(r_b, volume, area) in &m.body_points {
                let h = height(r_b);
                let wet = ((0.5 * slab - h) / slab).clamp(0.0, 1.0);
                if wet <= 0.0 || self.terrain.surface_at(world_x(r_b)) != Surface::Water {
                    continue;
                }
                let v_b = point_vel(r_b, Vec3::zeros());
                let drag = -0.5 * m.water.rho * par.c_d_withdraw * wet;
                let f_b = row_z * (m.water.rho * par.gravity * volume * wet)
                    + Vec3::new(
                        drag * area.x * v_b.x.abs() * v_b.x,
                        drag * area.y * v_b.y.abs() * v_b.y,
                        drag * area.z * v_b.z.abs() * v_b.z,
                    );
                apply(sink, (ForceSite::Body, Surface::Water), f_b, r_b, &mut force, &mut torque);
            }
        }
        if REPORT && self.terrain.surface_at(pos.x) == Surface::Water {
            out.report.body_depth = (-bottom).max(0.0);
            out.report.sunk = -top > par.sink_depth;
        }
        let force = rot * force; // world

        // Newton–Euler.
        let acc = force / m.mass + Vec3::new(0.0, 0.0, -par.gravity);
        let i_omega = m.inertia.component_mul(&omega);
        let domega = (torque - omega.cross(&i_omega)).component_div(&m.inertia);
        let dq = q.quaternion() * Quat::from_imag(omega) * 0.5;
        out.deriv[0] = x[7];
        out.deriv[1] = x[8];
        out.deriv[2] = x[9];
        if m.options.locked {
            out.deriv[1] = 0.0;
            out.deriv[7] = acc.x;
            out.deriv[9] = acc.z;
        } else {
            out.deriv[3] = dq.i;
            out.deriv[4] = dq.j;
            out.deriv[5] = dq.k;
            out.deriv[6] = dq.w;
            out.deriv[7] = acc.x;
            out.deriv[8] = acc.y;
            out.deriv[9] = acc.z;
            out.deriv[10] = domega.x;
            out.deriv[11] = domega.y;
            out.deriv[12] = domega.z;
        }
        out
    }
}

impl SpatialModel {
    /// A spatial robot with `params` (validated) and `options`.
    pub fn new(params: Params, options: SpatialOptions) -> Result<Self, ModelError> {
        Self::build(params, options, None)
    }

    /// A robot like this one with other `params` (validated): the linkage table is shared when
    /// the legs are the same (no allocation then — how randomised episodes rebuild the model).
    pub fn with_params(&self, params: Params) -> Result<Self, ModelError> {
        Self::build(params, self.options, Some(&self.table))
    }

    fn build(
        params: Params,
        options: SpatialOptions,
        reuse: Option<&LinkageTable>,
    ) -> Result<Self, ModelError> {
        params.validate()?;
        let p = &params;
        let half_w = 0.5 * p.robot_width;
        let hx = 0.5 * p.l6;
        let c = p.hip_offset_x;
        let hips = [
            Vec3::new(c + hx, half_w, -p.h_com),
            Vec3::new(c + hx, -half_w, -p.h_com),
            Vec3::new(c - hx, half_w, -p.h_com),
            Vec3::new(c - hx, -half_w, -p.h_com),
        ];
        let tail_tip = Vec3::new(-p.l_com - p.l_t * p.phi_t.cos(), 0.0, -p.l_t * p.phi_t.sin());
        let mut corners = [Vec3::zeros(); 8];
        for (i, c) in corners.iter_mut().enumerate() {
            let x = if i & 1 == 0 { p.l7 } else { -p.l_com };
            let y = if i & 2 == 0 { half_w } else { -half_w };
            let z = if i & 4 == 0 { 0.5 * p.robot_height } else { -0.5 * p.robot_height };
            *c = Vec3::new(x, y, z);
        }
        // The open frame: the box split into equal cells, each with its share of the solid
        // volume and of the solid projected areas.
        let volume = p.robot_mass / p.body_density / BODY_POINTS as Real;
        let (len, wid, hgt) = (p.l7 + p.l_com, p.robot_width, p.robot_height);
        let area = Vec3::new(wid * hgt, len * hgt, len * wid) * (p.body_solidity / BODY_POINTS as Real);
        let mut body_points = [(Vec3::zeros(), volume, area); BODY_POINTS];
        let [nx, ny, nz] = BODY_GRID;
        for (n, point) in body_points.iter_mut().enumerate() {
            let (i, j, k) = (n % nx, (n / nx) % ny, n / (nx * ny));
            let cell = |i: usize, n: usize| (i as Real + 0.5) / n as Real;
            point.0 = Vec3::new(
                -p.l_com + len * cell(i, nx),
                -0.5 * wid + wid * cell(j, ny),
                -0.5 * hgt + hgt * cell(k, nz),
            );
        }
        let linkage = Linkage::new(p);
        let table = match reuse {
            Some(t) if *t.linkage() == linkage => t.clone(),
            _ => LinkageTable::new(linkage)?,
        };
        Ok(Self {
            linkage,
            table,
            pad: Pad::new(p),
            water: Water::new(p),
            controller: PhaseController::new(p),
            drive: DcDrive::new(p),
            mass: p.body_mass(),
            inertia: Vec3::new(p.inertia_roll, p.inertia_pitch, p.inertia_yaw),
            tail_area: PI * p.r_t * p.r_t,
            tail_root: Vec3::new(-p.l_com, 0.0, 0.0),
            tail_normal: Vec3::new(-p.tail_pad_tilt.sin(), 0.0, p.tail_pad_tilt.cos()),
            mount_sc: p.pad_mount_angle.sin_cos(),
            shore_sc: if p.shore_angle >= FRAC_PI_2 { (1.0, 0.0) } else { p.shore_angle.sin_cos() },
            shore_slope: if p.shore_angle >= FRAC_PI_2 { Real::INFINITY } else { p.shore_angle.tan() },
            rod_len: p.l5 + p.l3,
            body_points,
            box_centre: Vec3::new(0.5 * (p.l7 - p.l_com), 0.0, 0.0),
            box_half: Vec3::new(0.5 * (p.l7 + p.l_com), half_w, 0.5 * p.robot_height),
            body_slab: p.robot_height / BODY_GRID[2] as Real,
            hips,
            tail_tip,
            corners,
            options,
            params,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The options.
    pub fn options(&self) -> SpatialOptions {
        self.options
    }

    /// Body mass M = m_r + 4γm (kg).
    pub fn mass(&self) -> Real {
        self.mass
    }

    /// Hip (crank axis) positions in the body frame (m), FL, FR, HL, HR.
    pub fn hips(&self) -> &[Vec3; LEGS] {
        &self.hips
    }

    /// Tail pad centre in the body frame (m).
    pub fn tail_tip(&self) -> Vec3 {
        self.tail_tip
    }

    /// The leg linkage.
    pub fn linkage(&self) -> &Linkage {
        &self.linkage
    }

    /// The footpad.
    pub fn pad(&self) -> &Pad {
        &self.pad
    }

    /// Lowest point of the robot in the body frame (legs, tail, box) for the given crank angles
    /// and pad deflections: the z the ground must be at to touch it when upright.
    fn lowest_point(&self, angles: &[Real; LEGS], theta: &[Real; LEGS]) -> Result<Real, ModelError> {
        let mut lowest = Real::INFINITY;
        for leg in 0..LEGS {
            let k = self.linkage.eval(-angles[leg])?;
            let pts = self.pad.points(k.p, Vec2::zeros(), k.phi, 0.0, theta[leg], 0.0);
            for (p2, _) in [pts.t, pts.q, pts.p] {
                lowest = lowest.min(self.hips[leg].z + p2.y);
            }
        }
        if self.options.tail {
            lowest = lowest.min(self.tail_tip.z);
        }
        if self.options.body_contact {
            lowest = lowest.min(-0.5 * self.params.robot_height);
        }
        Ok(lowest)
    }

    /// A robot at rest, upright, at `x`, with its cranks at the phases of `command` (FL at
    /// `crank_phase0`) turning at its frequency (a running start: [`SpatialState::set_crank_speeds`]
    /// stops them), pads undeflected, and the lowest point `clearance` (m) above the surface.
    pub fn initial_state(
        &self,
        command: &Command,
        x: Real,
        crank_phase0: Real,
        clearance: Real,
    ) -> Result<SpatialState, ModelError> {
        let speed = (TAU * command.freq_hz).clamp(0.0, self.controller.max_speed());
        let angles: [Real; LEGS] = std::array::from_fn(|i| crank_phase0 + command.offset(i));
        let z = clearance - self.lowest_point(&angles, &[0.0; LEGS])?;
        let mut s = [0.0; STATE_LEN];
        s[0] = x;
        s[2] = z;
        s[6] = 1.0;
        s[idx::PSI..idx::PSI + LEGS].copy_from_slice(&angles);
        s[idx::DPSI..idx::DPSI + LEGS].fill(speed);
        Ok(SpatialState { x: s, ref_phase: crank_phase0, cavities: [Cavity::Dry; PADS], t: 0.0 })
    }

    /// The drive of each crank held over the next step of `dt` from `state` under `command`:
    /// the controller's voltage (DC motors) or the planned acceleration (kinematic cranks).
    fn plan_drive(&self, state: &SpatialState, command: &Command, dt: Real) -> [Real; LEGS] {
        let w = (TAU * command.freq_hz).clamp(0.0, self.controller.max_speed());
        std::array::from_fn(|i| {
            let (angle, speed) = (state.crank_angle(i), state.crank_speed(i));
            let target = state.ref_phase + command.offset(i);
            if self.options.kinematic_cranks {
                self.controller.plan(angle, speed, target, w, dt)
            } else {
                self.drive.voltage(angle, speed, target, w)
            }
        })
    }

    /// One physics step of `dt` (s) under `command` on `terrain`: sets each crank's drive for the
    /// step (motor voltage, or the kinematic crank's acceleration), updates the pads' cavities and
    /// integrates body, pads, cranks and energies with Lawson RK4. Returns the report at the
    /// step's start.
    pub fn step(
        &self,
        terrain: &Terrain,
        state: &mut SpatialState,
        command: &Command,
        dt: Real,
    ) -> Result<StepReport, ModelError> {
        let w = (TAU * command.freq_hz).clamp(0.0, self.controller.max_speed());
        let mut stage = Stage {
            model: self,
            terrain,
            drive: self.plan_drive(state, command, dt),
            cavities: state.cavities,
            split: true,
        };
        let ev = stage.eval(state.t, &state.x);
        let mut changed = false;
        for (pad, (cavity, &wet)) in stage.cavities.iter_mut().zip(&ev.wet).enumerate() {
            // A pad found wet at the step's start entered during the step before: date the entry
            // at that step's middle (unbiased), not at its end.
            let t_seal = if pad == LEGS { self.water.t_seal_tail } else { self.water.t_seal };
            let next = match cavity.advance(wet, state.t, t_seal) {
                Cavity::Open { since } if *cavity == Cavity::Dry => Cavity::Open { since: since - 0.5 * dt },
                other => other,
            };
            changed |= next != *cavity;
            *cavity = next;
        }
        // The forces at the step's start do not depend on these transitions — a dry cavity
        // counts as open and an open one seals at its exact time (`Cavity::is_open_at`) — so
        // the evaluation above stands (checked in debug builds, which the tests use).
        if cfg!(debug_assertions) && changed {
            let again = stage.eval(state.t, &state.x);
            debug_assert!(
                again.deriv == ev.deriv,
                "a cavity transition changed the forces at t = {}",
                state.t
            );
        }
        // Lawson RK4: the pads' linear spring–damper (the stiffest term: K_d/𝓘 ≈ 2.7e3 s⁻¹ holds
        // plain RK4 below ~0.5 ms) by its exact flow, the rest by RK4.
        let e = self.pad.linear_flow(0.5 * dt);
        let flow = |x: &[Real; STATE_LEN]| {
            let mut y = *x;
            for leg in 0..LEGS {
                let (th, w) = (x[idx::THETA + leg], x[idx::DTHETA + leg]);
                y[idx::THETA + leg] = e[0][0] * th + e[0][1] * w;
                y[idx::DTHETA + leg] = e[1][0] * th + e[1][1] * w;
            }
            y
        };
        let mut x = lawson_rk4_step_with_k1(&stage, state.t, &state.x, &ev.deriv, dt, flow);
        let inv_n = 1.0 / (x[3] * x[3] + x[4] * x[4] + x[5] * x[5] + x[6] * x[6]).sqrt();
        for v in &mut x[3..7] {
            *v *= inv_n;
        }
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(ModelError::Diverged { t: state.t + dt, what: format!("spatial state[{i}]") });
        }
        // A finite but absurd state is a blow-up too (a 100 g robot never moves like this).
        let speed = (x[idx::VEL] * x[idx::VEL]
            + x[idx::VEL + 1] * x[idx::VEL + 1]
            + x[idx::VEL + 2] * x[idx::VEL + 2])
            .sqrt();
        let spin = (x[idx::OMEGA] * x[idx::OMEGA]
            + x[idx::OMEGA + 1] * x[idx::OMEGA + 1]
            + x[idx::OMEGA + 2] * x[idx::OMEGA + 2])
            .sqrt();
        if speed > MAX_SPEED || spin > MAX_SPIN {
            return Err(ModelError::Diverged {
                t: state.t + dt,
                what: format!("motion: speed {speed:.3e} m/s (limit {MAX_SPEED}), spin {spin:.3e} rad/s (limit {MAX_SPIN})"),
            });
        }
        state.x = x;
        state.cavities = stage.cavities;
        state.ref_phase += w * dt;
        state.t += dt;
        Ok(ev.report)
    }

    /// Every force on the robot at `state` on `terrain`, at its world point, without stepping:
    /// the equations of motion evaluated once at the state as it is (cranks at their current
    /// angle and speed, cavities as stored). Zero forces are left out. For rendering and
    /// inspection; [`SpatialModel::step`] does not call it.
    pub fn applied_forces(&self, terrain: &Terrain, state: &SpatialState) -> Vec<AppliedForce> {
        let stage = Stage {
            model: self,
            terrain,
            drive: [0.0; LEGS], // the forces do not depend on it
            cavities: state.cavities,
            split: false,
        };
        let mut forces = Vec::new();
        stage.eval_with::<_, true>(state.t, &state.x, &mut forces);
        forces
    }

    /// Linear momentum (kg m/s) and angular momentum about the COM in the world frame
    /// (kg m²/s) of the body (the pads' own rotation is not included).
    pub fn momentum(&self, state: &SpatialState) -> (Vec3, Vec3) {
        let rot = state.orientation().to_rotation_matrix().into_inner();
        let l_body = self.inertia.component_mul(&state.omega());
        (state.velocity() * self.mass, rot * l_body)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A stage with the motors off and every pad dry.
    fn still<'a>(model: &'a SpatialModel, terrain: &'a Terrain) -> Stage<'a> {
        Stage { model, terrain, drive: [0.0; LEGS], cavities: [Cavity::Dry; PADS], split: false }
    }

    #[test]
    fn a_point_under_water_next_to_a_bank_meets_its_face_not_its_top() {
        let vertical = Params { shore_angle: FRAC_PI_2, ..Params::default() };
        let m = SpatialModel::new(vertical, SpatialOptions::default()).unwrap();
        let terrain = Terrain::from_segments(&[(Surface::Ground, 1.0), (Surface::Water, 2.0)]).unwrap();
        let stage = still(&m, &terrain);
        let a = m.params().contact_a;
        // 2 mm into the bank, 20 mm below its top: pushed back out toward the water.
        let f = stage.ground_force(Vec3::new(0.998, 0.0, -0.02), Vec3::zeros(), a);
        assert!((f.x - a * 0.002f64.powi(3)).abs() < 1e-9 && f.z == 0.0, "{f:?}");
        // Over water there is no ground at all; far from the bank the top holds as before.
        assert_eq!(stage.ground_force(Vec3::new(1.01, 0.0, -0.02), Vec3::zeros(), a), Vec3::zeros());
        let top = stage.ground_force(Vec3::new(0.5, 0.0, -0.001), Vec3::zeros(), a);
        assert!((top.z - a * 1e-9).abs() < 1e-9 && top.x == 0.0);
    }

    #[test]
    fn a_point_over_a_beach_meets_the_bed_along_its_normal() {
        let p = Params { shore_angle: 20f64.to_radians(), ..Params::default() };
        let (sin, cos) = p.shore_angle.sin_cos();
        let m = SpatialModel::new(p, SpatialOptions::default()).unwrap();
        let terrain =
            Terrain::from_segments(&[(Surface::Ground, 1.0), (Surface::Water, 2.0), (Surface::Ground, 1.0)])
                .unwrap();
        let stage = still(&m, &terrain);
        let a = m.params().contact_a;
        // 0.1 m from the first shore the bed is 0.1 tan 20° deep; 2 mm (vertically) below it the
        // point is 2 cos 20° mm into the bed, pushed along the bed's normal, which leans back
        // toward the shore.
        let bed = -0.1 * sin / cos;
        let f = stage.ground_force(Vec3::new(1.1, 0.0, bed - 0.002), Vec3::zeros(), a);
        let f_n = a * (0.002 * cos).powi(3);
        assert!((f - Vec3::new(sin, 0.0, cos) * f_n).norm() < 1e-9 * f_n, "{f:?}");
        // Above the bed, the water alone; near the far shore the bed leans the other way.
        assert_eq!(stage.ground_force(Vec3::new(1.1, 0.0, bed + 0.001), Vec3::zeros(), a), Vec3::zeros());
        let far = stage.ground_force(Vec3::new(2.9, 0.0, bed - 0.002), Vec3::zeros(), a);
        assert!((far - Vec3::new(-sin, 0.0, cos) * f_n).norm() < 1e-9 * f_n, "{far:?}");
        // Sliding along the bed: friction in its plane, against the motion.
        let v = Vec3::new(cos, 0.0, -sin); // down the slope
        let f = stage.ground_force(Vec3::new(1.1, 0.0, bed - 0.002), v, a);
        assert!(f.dot(&v) < 0.0 && (f.dot(&Vec3::new(sin, 0.0, cos)) - f_n).abs() < 1e-9);
        // Far out the water is deeper than any leg reaches: nothing below the surface.
        assert_eq!(stage.ground_force(Vec3::new(2.0, 0.0, -0.1), Vec3::zeros(), a), Vec3::zeros());
    }

    #[test]
    fn hips_follow_model_md() {
        let m = SpatialModel::new(Params::default(), SpatialOptions::default()).unwrap();
        assert_eq!(m.hips()[0], Vec3::new(0.086625, 0.0625, -0.002));
        assert_eq!(m.hips()[3], Vec3::new(-0.086625, -0.0625, -0.002));
        let tail = m.tail_tip();
        assert!((tail.x + 0.12 + 0.1 * 30f64.to_radians().cos()).abs() < 1e-12);
        assert!((tail.z + 0.05).abs() < 1e-12);
    }
}
