//! The spatial robot's equations of motion within one step (docs/model.md §9): [`Stage`]
//! evaluates the state's derivative — each leg's ground contacts, water forces and crank drive
//! (docs/model.md §9.2, §9.3), the pad equation (Eq. 11, docs/model.md §3), the tail
//! (docs/model.md §9.7), the open-frame body (docs/model.md §9.4) and Newton–Euler for the body
//! — with each crank's drive held over the step, and hands every force to a [`ForceSink`]. The
//! physics step ([`SpatialModel::step`]) calls it once per Runge–Kutta stage.

use super::forces::{ForceSink, ForceSite};
use super::model::{SpatialModel, StepReport};
use super::state::{idx, LEGS, PADS, STATE_LEN};
use crate::drive::motor::MotorState;
use crate::dynamics::integrator::OdeSystem;
use crate::dynamics::leg_contact::{point_stiffness, TIP};
use crate::dynamics::water::Cavity;
use crate::math::{cross, perp, rotate, Quat, Real, Vec2, Vec3};
use crate::model::terrain::{Surface, Terrain};
use nalgebra::UnitQuaternion;

/// A leg's contact points lie within this distance of its foot joint P along world x (m): the
/// pad (40 mm) and its edges (± 20 mm across, whatever the heading), with a margin.
const REACH_X: Real = 0.15;
/// ... and no lower than this below its crank axis (m): P is at most 83 mm from the axis, the
/// pad reaches 40 mm beyond it, its edges 20 mm across.
const REACH_DOWN: Real = 0.15;

/// The part of a straight rod below the surface, given the heights of its ends `h0`, `h1` (m)
/// and its `length`: (distance of the wetted part's middle from the first end, wetted length),
/// `None` when dry.
#[inline]
pub(super) fn wetted_span(h0: Real, h1: Real, length: Real) -> Option<(Real, Real)> {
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
pub(super) struct Stage<'a> {
    pub(super) model: &'a SpatialModel,
    pub(super) terrain: &'a Terrain,
    pub(super) drive: [Real; LEGS],
    pub(super) cavities: [Cavity; PADS],
    /// Leave the pads' linear spring–damper out of the derivative (the step applies its exact
    /// flow: Lawson RK4); `false` gives the whole derivative.
    pub(super) split: bool,
}

/// Evaluation output: derivative, and the report and wetness for the step's start.
pub(super) struct Eval {
    pub(super) deriv: [Real; STATE_LEN],
    pub(super) report: StepReport,
    pub(super) wet: [bool; PADS],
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

/// Leg-plane (x forward, y up) vector to the body frame at lateral offset `y`.
#[inline]
fn body_of(v: Vec2, y: Real) -> Vec3 {
    Vec3::new(v.x, y, v.y)
}

impl Stage<'_> {
    #[inline]
    pub(super) fn eval(&self, t: Real, x: &[Real; STATE_LEN]) -> Eval {
        self.eval_with::<(), true>(t, x, &mut ())
    }

    /// The derivative at (`t`, `x`), handing every force to `sink`.
    /// Without `REPORT` the report (crank torques, lift, contacts, surfaces) is left empty.
    pub(super) fn eval_with<S: ForceSink, const REPORT: bool>(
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
                let [a_tip, a_pivot, a_joint] = point_stiffness(par);
                let points = [
                    (pts.t, jac.t.1, share * a_tip, on_pad),
                    (pts.q, jac.q.1, share * a_pivot, on_pad),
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
                        if i == TIP {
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
                + pad.tip_moment(e, f_tip_leg)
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
