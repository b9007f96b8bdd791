//! What a viewer needs to draw one robot: [`RenderState`], computed on demand from the robot's
//! current state (never while stepping) — the body pose and box, every leg's linkage points and
//! deflected pad, the tail, the forces of ground and water at their points and the cavity
//! states. A pure function of (model, terrain, state): it reads the state and changes nothing.
//!
//! Every point is in the world frame (x forward, y left, z up; the surface at z = 0). The
//! forces are those the equations of motion apply at that state
//! ([`SpatialModel::applied_forces`]); [`RenderState::resultant`] sums them per part and
//! surface at their magnitude-weighted centre, one arrow per leg, tail or body.

use crate::dynamics::water::Cavity;
use crate::env::RobotState;
use crate::error::ModelError;
use crate::math::{Real, Vec2, Vec3};
use crate::model::terrain::{Surface, Terrain};
use crate::spatial::{idx, AppliedForce, ForceSite, SpatialModel, SpatialState, LEGS};

/// One leg's geometry, world frame (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegRender {
    /// Crank axis O2 (the hip).
    pub o2: Vec3,
    /// Crank pin A.
    pub a: Vec3,
    /// Rocker pin B.
    pub b: Vec3,
    /// Rocker pivot O4.
    pub o4: Vec3,
    /// Foot joint P.
    pub foot: Vec3,
    /// The deflected PRBM pad as a polyline: foot joint P, pseudo-pivot Q, tip T.
    pub pad: [Vec3; 3],
    /// Pad deflection θ_t (rad).
    pub theta: Real,
    /// Crank progress angle ψ (rad, unwrapped).
    pub crank_angle: Real,
    /// Surface under the foot joint.
    pub surface: Surface,
    /// Air-cavity state of the pad.
    pub cavity: Cavity,
}

/// Everything drawn of one robot at one instant (world frame, SI units).
#[derive(Debug, Clone, PartialEq)]
pub struct RenderState {
    /// Time (s).
    pub t: Real,
    /// COM position (m).
    pub position: Vec3,
    /// Orientation quaternion [x, y, z, w] (body to world).
    pub quaternion: [Real; 4],
    /// Centre of the body box (m); it is `position` shifted along the body's x axis, since the
    /// box reaches l7 ahead of the COM and l_COM behind it.
    pub body_center: Vec3,
    /// Half extents of the body box along the body's axes (m).
    pub body_half_size: Vec3,
    /// The legs, FL, FR, HL, HR.
    pub legs: [LegRender; LEGS],
    /// Tail rod: its root at the body's rear and the tail pad's centre (m).
    pub tail: [Vec3; 2],
    /// Tail pad radius r_t (m).
    pub tail_radius: Real,
    /// Air-cavity state of the tail pad.
    pub tail_cavity: Cavity,
    /// Radius of the foot pads' disk, r_l / 2 (m).
    pub pad_radius: Real,
    /// Every non-zero force on the robot at its point.
    pub forces: Vec<AppliedForce>,
}

impl RenderState {
    /// The resultant of the forces on `site` from `surface` and its point of application (the
    /// magnitude-weighted centre of their points); `None` when there are none.
    pub fn resultant(&self, site: ForceSite, surface: Surface) -> Option<(Vec3, Vec3)> {
        let (mut total, mut centre, mut weight) = (Vec3::zeros(), Vec3::zeros(), 0.0);
        for f in self.forces.iter().filter(|f| f.site == site && f.surface == surface) {
            let w = f.force.norm();
            total += f.force;
            centre += f.point * w;
            weight += w;
        }
        (weight > 0.0).then(|| (centre / weight, total))
    }
}

/// The render state of a robot of `model` in `state` on `terrain`.
///
/// Errors only if a crank angle makes the linkage fail to close, which a validated model never
/// does.
pub fn render_state(
    model: &SpatialModel,
    terrain: &Terrain,
    state: &SpatialState,
) -> Result<RenderState, ModelError> {
    let par = model.params();
    let pos = state.position();
    let q = state.orientation();
    let rot = q.to_rotation_matrix().into_inner();
    let world = |r_b: Vec3| pos + rot * r_b;
    let leg_of = |leg: usize| -> Result<LegRender, ModelError> {
        let psi = state.crank_angle(leg);
        let k = model.linkage().eval(-psi)?;
        let hip = model.hips()[leg];
        let theta = state.x[idx::THETA + leg];
        let pts = model.pad().points(k.p, Vec2::zeros(), k.phi, 0.0, theta, 0.0);
        let at = |p2: Vec2| world(hip + Vec3::new(p2.x, 0.0, p2.y));
        let foot = at(k.p);
        Ok(LegRender {
            o2: world(hip),
            a: at(k.a),
            b: at(k.b),
            o4: at(model.linkage().o4()),
            foot,
            pad: [foot, at(pts.q.0), at(pts.t.0)],
            theta,
            crank_angle: psi,
            surface: terrain.surface_at(foot.x),
            cavity: state.cavities[leg],
        })
    };
    let centre_x = 0.5 * (par.l7 - par.l_com);
    let c = q.quaternion();
    Ok(RenderState {
        t: state.t,
        position: pos,
        quaternion: [c.i, c.j, c.k, c.w],
        body_center: world(Vec3::new(centre_x, 0.0, 0.0)),
        body_half_size: Vec3::new(0.5 * (par.l7 + par.l_com), 0.5 * par.robot_width, 0.5 * par.robot_height),
        legs: [leg_of(0)?, leg_of(1)?, leg_of(2)?, leg_of(3)?],
        tail: [world(Vec3::new(-par.l_com, 0.0, 0.0)), world(model.tail_tip())],
        tail_radius: par.r_t,
        tail_cavity: state.cavities[LEGS],
        pad_radius: 0.5 * par.r_l,
        forces: model.applied_forces(terrain, state),
    })
}

impl RobotState {
    /// This robot's [`RenderState`] (see [`render_state`]).
    pub fn render_state(&self) -> Result<RenderState, ModelError> {
        render_state(self.model(), self.terrain(), &self.physics)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::drive::Command;
    use crate::env::{EnvConfig, RobotEnv, TerrainPreset, OBS_DIM};
    use crate::rng::Rng;

    fn running_robot() -> (RobotEnv, RobotState) {
        // A control step that does not divide the 0.1 s crank period (no stroboscope).
        let config = EnvConfig { terrain: TerrainPreset::Water, control_dt: 0.0075, ..EnvConfig::default() };
        let env = RobotEnv::new(config).unwrap();
        let mut state = env.reset(Rng::new(3)).unwrap();
        let mut obs = [0.0f32; OBS_DIM];
        for _ in 0..30 {
            env.advance(&mut state, &Command::trot(10.0), &mut obs);
        }
        (env, state)
    }

    #[test]
    fn linkage_closes_and_the_pad_has_its_length() {
        let (env, state) = running_robot();
        let r = state.render_state().unwrap();
        let p = env.base_model().params();
        for leg in &r.legs {
            assert!(((leg.a - leg.o2).norm() - p.l2).abs() < 1e-12);
            assert!(((leg.b - leg.a).norm() - p.l3).abs() < 1e-12);
            assert!(((leg.b - leg.o4).norm() - p.l4).abs() < 1e-12);
            assert!(((leg.foot - leg.a).norm() - p.l5).abs() < 1e-12);
            assert!(((leg.o4 - leg.o2).norm() - p.l1).abs() < 1e-12);
            let len = (leg.pad[1] - leg.pad[0]).norm() + (leg.pad[2] - leg.pad[1]).norm();
            assert!((len - p.r_l).abs() < 1e-12);
        }
        assert!(((r.tail[1] - r.tail[0]).norm() - p.l_t).abs() < 1e-12);
        assert_eq!(r.position, state.physics.position());
    }

    #[test]
    fn forces_are_a_pure_query_and_act_where_the_water_is() {
        let (env, mut state) = running_robot();
        let before = state.physics.clone();
        let r = state.render_state().unwrap();
        assert_eq!(state.physics, before);
        assert_eq!(r, state.render_state().unwrap(), "same state, same answer");
        assert!(r.resultant(ForceSite::Leg(0), Surface::Ground).is_none());
        let mut obs = [0.0f32; OBS_DIM];
        let mut wet_legs = 0;
        for _ in 0..20 {
            let r = state.render_state().unwrap();
            // (The slap acts at the pad's centre, which may be just above the surface.)
            assert!(r.forces.iter().all(|f| f.surface == Surface::Water && f.point.z < r.pad_radius));
            for leg in 0..LEGS {
                if let Some((point, force)) = r.resultant(ForceSite::Leg(leg), Surface::Water) {
                    assert!(point.z < r.pad_radius && force.norm() > 0.0);
                    assert!(r.legs[leg].cavity != Cavity::Dry || r.legs[leg].pad[2].z < 0.0);
                    wet_legs += 1;
                }
            }
            env.advance(&mut state, &Command::trot(10.0), &mut obs);
        }
        assert!(wet_legs > 0, "the pads stroke the water");
    }

    #[test]
    fn forces_are_those_the_step_applies() {
        // The vertical water force on legs and tail is the step's reported lift, evaluated at
        // the same state (wherever no cavity changes at the step's start).
        let (env, state) = running_robot();
        let model = state.model();
        let terrain = state.terrain();
        let mut physics = state.physics.clone();
        let command = Command::trot(10.0);
        let mut compared = 0;
        for _ in 0..500 {
            let forces = model.applied_forces(terrain, &physics);
            let before = physics.cavities;
            let report = model.step(terrain, &mut physics, &command, env.config().dt).unwrap();
            let unchanged = before.iter().zip(&physics.cavities).all(|(a, b)| a.code() == b.code());
            if unchanged {
                let lift: Real = forces
                    .iter()
                    .filter(|f| f.surface == Surface::Water && f.site != ForceSite::Body)
                    .map(|f| f.force.z)
                    .sum();
                assert!(
                    (lift - report.lift).abs() <= 1e-12 * (1.0 + lift.abs()),
                    "{lift} vs {}",
                    report.lift
                );
                compared += 1;
            }
        }
        assert!(compared > 400);
    }
}
