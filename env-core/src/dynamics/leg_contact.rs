//! A leg's ground contact, the one assembly both robots use (Eq. 8, docs/model.md §3–4): the
//! leg's contact points — the pad tip T, the pseudo-pivot Q and the foot joint P, in that order —
//! with their normal stiffness, and the ground's force on one point: Eq. 8's normal force from
//! the penetration and its rate and, only on a point that presses, the friction the model
//! applies (the regularised law along the ground line in the planar model, in the ground's plane
//! in the spatial one, or the planar `paper` mode's stick/slip). Each model applies the result
//! where it acts: on the body at the point and, for the tip, on the pad ([`Pad::tip_moment`],
//! Eq. 11); the spatial model also loads the crank by virtual work.
//!
//! [`Pad::tip_moment`]: crate::model::pad::Pad::tip_moment

use crate::dynamics::contact::normal_force;
use crate::math::{Real, Vec2};
use crate::model::pad::PadPoints;
use crate::model::params::Params;

/// Contact points per leg: tip T, pseudo-pivot Q, joint P.
pub const POINTS: usize = 3;

/// Index of the tip among a leg's contact points (the point whose force also bends the pad).
pub const TIP: usize = 0;

/// A pad's contact points (position, velocity) in the order T, Q, P.
#[inline]
pub fn contact_points(pts: &PadPoints) -> [(Vec2, Vec2); POINTS] {
    [pts.t, pts.q, pts.p]
}

/// The normal stiffness a of Eq. 8 at each contact point, T, Q, P (N/m³): `contact_a` at the
/// tip, `contact_a · joint_contact` at the rigid points Q and P (docs/model.md §3; 0 is the
/// paper's tip-only contact).
#[inline]
pub fn point_stiffness(params: &Params) -> [Real; POINTS] {
    let joint = params.contact_a * params.joint_contact;
    [params.contact_a, joint, joint]
}

/// The ground's force on one contact point `penetration` (m, > 0 inside the ground) deep,
/// moving along the ground's outward normal at `v_n` (m/s), with normal stiffness `stiffness`
/// and damping `contact_b` (Eq. 8, docs/model.md §4): `None` when the point does not press —
/// outside the ground, or leaving it faster than 1/b — else the normal force F_n > 0 (N) and the
/// tangential force `friction(F_n)`, which is evaluated only then.
#[inline]
pub fn point_force<F>(
    penetration: Real,
    v_n: Real,
    stiffness: Real,
    contact_b: Real,
    friction: impl FnOnce(Real) -> F,
) -> Option<(Real, F)> {
    let f_n = normal_force(penetration, v_n, stiffness, contact_b);
    if f_n <= 0.0 {
        return None;
    }
    Some((f_n, friction(f_n)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_joints_carry_the_joint_share_of_the_tip_stiffness() {
        let p = Params { joint_contact: 0.5, ..Params::default() };
        assert_eq!(point_stiffness(&p), [p.contact_a, 0.5 * p.contact_a, 0.5 * p.contact_a]);
        let tip_only = Params { joint_contact: 0.0, ..Params::default() };
        assert_eq!(point_stiffness(&tip_only)[1..], [0.0, 0.0]);
    }

    #[test]
    fn only_a_pressing_point_feels_the_ground_and_its_friction() {
        let p = Params::default();
        let (a, b) = (p.contact_a, p.contact_b);
        let (f_n, f_t) = point_force(1e-3, 0.0, a, b, |f_n| -0.5 * f_n).unwrap();
        assert_eq!(f_n, normal_force(1e-3, 0.0, a, b));
        assert_eq!(f_t, -0.5 * f_n);
        let mut asked = false;
        assert_eq!(point_force(-1e-3, 0.0, a, b, |_| asked = true), None, "above the ground");
        assert_eq!(point_force(1e-3, 2.0 / b, a, b, |_| asked = true), None, "pulling out");
        assert!(!asked, "no friction without a normal force");
    }
}
