//! The ground under a point of the spatial robot (docs/model.md §4, §9.5): level ground, the
//! beach that descends under the water next to it at `shore_angle`, or a vertical bank's face;
//! and the contact force there — Eq. 8's normal force along the surface's normal with the
//! regularised friction in 3-D, through the per-point contact both robots share
//! ([`crate::dynamics::leg_contact::point_force`]). Every ground contact of the robot (feet,
//! tail pad, body corners) goes through [`Stage::ground_force`].

use super::stage::{Frame, Stage};
use crate::dynamics::contact::regularized_friction_3d;
use crate::dynamics::leg_contact::point_force;
use crate::math::{Real, Vec3};
use crate::model::terrain::Surface;

impl Stage<'_> {
    /// Ground force on body point `r_b` moving at `v_b` (both body frame), in the body frame
    /// (regularised friction needs the world velocity).
    #[inline]
    pub(super) fn ground_on(&self, frame: &Frame, r_b: Vec3, v_b: Vec3, stiffness: Real) -> Vec3 {
        // The contact needs the point's world x and height only.
        let p_w = Vec3::new(frame.world_x(r_b), 0.0, frame.height(r_b));
        frame.rot_t * self.ground_force(p_w, frame.rot * v_b, stiffness)
    }

    /// Ground force on a point at world `p` moving at `v` (regularised friction in 3-D): the
    /// level ground, the beach under the water next to it (docs/model.md §9.5) or, when the shore is
    /// vertical, the bank's face.
    #[inline]
    pub(super) fn ground_force(&self, p: Vec3, v: Vec3, stiffness: Real) -> Vec3 {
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
            // Next to a beach the ground is the corner of its level top and the bed's plane: a
            // point below both is as deep as its distance to the nearer one, so the depth is
            // continuous across the shoreline (there the bed's distance, depth · cos, meets the
            // water side's), however steep the beach.
            (Surface::Ground, Some((dist, out))) if !vertical && dist * sin + depth * cos < depth => {
                (Vec3::new(out * sin, 0.0, cos), dist * sin + depth * cos)
            }
            (Surface::Ground, _) => (Vec3::z(), depth),
        };
        let v_n = v.dot(&normal);
        let friction = |f_n| regularized_friction_3d(f_n, v - normal * v_n, par.mu_k, par.v_s);
        match point_force(penetration, v_n, stiffness, par.contact_b, friction) {
            Some((f_n, f_t)) => normal * f_n + f_t,
            None => Vec3::zeros(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::water::Cavity;
    use crate::math;
    use crate::model::params::Params;
    use crate::model::terrain::Terrain;
    use crate::spatial::{SpatialModel, SpatialOptions, LEGS, PADS};
    use std::f64::consts::FRAC_PI_2;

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
        assert!((f.x - a * math::powi(0.002, 3)).abs() < 1e-9 && f.z == 0.0, "{f:?}");
        // Over water there is no ground at all; far from the bank the top holds as before.
        assert_eq!(stage.ground_force(Vec3::new(1.01, 0.0, -0.02), Vec3::zeros(), a), Vec3::zeros());
        let top = stage.ground_force(Vec3::new(0.5, 0.0, -0.001), Vec3::zeros(), a);
        assert!((top.z - a * 1e-9).abs() < 1e-9 && top.x == 0.0);
    }

    #[test]
    fn a_point_over_a_beach_meets_the_bed_along_its_normal() {
        let p = Params { shore_angle: 20f64.to_radians(), ..Params::default() };
        let (sin, cos) = math::sin_cos(p.shore_angle);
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
        let f_n = a * math::powi(0.002 * cos, 3);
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
    fn the_force_is_continuous_across_the_shoreline_however_steep_the_beach() {
        // A sunken foot crossing from the beach onto the ground: the depth it is pushed out of
        // must not jump (it did from depth · cos to depth: at 87° twenty times the penetration).
        for degrees in [10.0, 30.0, 45.0, 60.0, 87.0] {
            let p = Params { shore_angle: f64::to_radians(degrees), ..Params::default() };
            let m = SpatialModel::new(p, SpatialOptions::default()).unwrap();
            let terrain = Terrain::from_segments(&[(Surface::Ground, 1.0), (Surface::Water, 2.0)]).unwrap();
            let stage = still(&m, &terrain);
            let a = m.params().contact_a;
            let force = |x: Real| stage.ground_force(Vec3::new(x, 0.0, -0.003), Vec3::zeros(), a).norm();
            // 3 mm deep, a nanometre either side of the shoreline.
            let (ground, beach) = (force(1.0 - 1e-9), force(1.0 + 1e-9));
            assert!(ground > 0.0 && beach > 0.0, "{degrees}°: {ground} {beach}");
            assert!((ground - beach).abs() < 0.01 * ground, "{degrees}°: ground {ground} N, beach {beach} N");
        }
    }
}
