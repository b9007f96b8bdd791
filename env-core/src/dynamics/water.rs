//! Water-surface forces (Eq. 14; Glasheen & McMahon; docs/model.md §5): the stroke drag and hydrostatic
//! support on a footpad integrated over its deflected length, the slap at entry, the air-cavity
//! state of each pad, and buoyancy and drag on the body box. The surface is the line y = 0.
//!
//! The footpad is a disk of diameter r_l (= 2 r_f) lying along the PRBM pad: sample points at
//! the midpoints of `SAMPLES` equal stretches from the joint P to the tip T, each carrying the
//! chord area of the disk there (normalised so the areas add up to the disk's). Samples on the
//! rigid stub P→Q push on the body only; samples on the link Q→T also bend the pad, so drag
//! deflects the compliant member and the deflection reduces the lift in the dynamic loop.
//!
//! On each wetted sample (depth h = −y > 0), along the pad's normal n (from its bottom face, which
//! strikes the water, to its top face, behind which the cavity opens; fixed to the pad so that it
//! turns with a folding pad) and with u_n = v·n:
//! - stroke (u_n < 0): C_D* ½ ρ u_n² dA along +n (Eq. 14);
//! - hydrostatic, while the cavity is open: C_D* ρ g h dA along +n (Eq. 14);
//! - top face first (u_n > 0): nothing while the cavity is open and the element pulls out
//!   upward (into its air cavity); otherwise (sealed, or moving forward or down into the water)
//!   C_D,w ½ ρ u_n² dA along −n. Without this, a tilted pad sliding forward would meet no water
//!   and the hydrostatic thrust on it would accelerate the robot without bound.
//!
//! Slap: the impulse (4/3) ρ r_f³ u delivered over the first r_f/2 of penetration is applied as
//! the force (8/3) ρ r_f² u_n² (whose integral over a penetration of r_f/2 at speed u is exactly
//! that impulse) at the pad's centre while its deepest point is less than r_f/2 deep, the pad
//! moves into the water and its cavity is open. Every entry slaps once.
//!
//! Air cavity: `Dry` → `Open` when a sample first gets wet; `Open` → `Sealed` t_seal =
//! 2.285 √(r_f/g) later; back to `Dry` when the pad is out of the water.

use crate::math::{cross, dir, dir_perp, Real, Vec2};
use crate::model::pad::PadPoints;
use crate::model::params::Params;

/// Sample points along each pad.
pub const SAMPLES: usize = 8;

/// Air-cavity state of one pad.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Cavity {
    /// Out of the water.
    #[default]
    Dry,
    /// In the water, cavity open to the air since time `since` (s).
    Open {
        /// Entry time (s).
        since: Real,
    },
    /// In the water, cavity sealed: no hydrostatic support, withdrawal meets water.
    Sealed,
}

impl Cavity {
    /// The state at the start of a step at time `t` for a pad that is (`wet`) or is not in the
    /// water, given the state before and the seal time `t_seal` (s).
    pub fn advance(self, wet: bool, t: Real, t_seal: Real) -> Self {
        match (self, wet) {
            (_, false) => Cavity::Dry,
            (Cavity::Dry, true) => Cavity::Open { since: t },
            (Cavity::Open { since }, true) if t - since >= t_seal => Cavity::Sealed,
            (other, true) => other,
        }
    }

    /// Whether hydrostatic support and free pull-out hold (open, or about to open).
    pub fn is_open(self) -> bool {
        !matches!(self, Cavity::Sealed)
    }

    /// [`Cavity::is_open`] at time `t` within a step: an open cavity seals at exactly
    /// `since + t_seal`, not at the next step's start (which would hold it open up to a step
    /// too long — a bias that grows with the step).
    #[inline]
    pub fn is_open_at(self, t: Real, t_seal: Real) -> bool {
        match self {
            Cavity::Sealed => false,
            Cavity::Open { since } => t - since < t_seal,
            Cavity::Dry => true,
        }
    }

    /// Small integer code: 0 dry, 1 open, 2 sealed.
    pub fn code(self) -> u8 {
        match self {
            Cavity::Dry => 0,
            Cavity::Open { .. } => 1,
            Cavity::Sealed => 2,
        }
    }
}

/// Water constants derived from [`Params`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Water {
    /// Density ρ (kg/m³).
    pub rho: Real,
    /// Pad edge area 2 r_f × thickness (m²) and its drag coefficient.
    edge: (Real, Real),
    /// ½ρ 1.328 √ν: the skin-friction factor before 1/√L.
    skin: Real,
    /// 1/√(2 r_f) and 1/√(2 r_t): the footpad's and tail pad's length factors.
    inv_sqrt_length: (Real, Real),
    /// Rod diameter (m) and cross-flow drag coefficient.
    rod: (Real, Real),
    g: Real,
    c_d_star: Real,
    c_d_withdraw: Real,
    r_f: Real,
    /// Cavity seal time t_seal (s) of a footpad.
    pub t_seal: Real,
    /// Cavity seal time of the tail pad (s): the same law with its radius r_t.
    pub t_seal_tail: Real,
    /// The tail pad's edge area 2 r_t × thickness (m²).
    tail_edge: Real,
    stub: Real,
    link: Real,
    /// Per sample: distance from P along the pad (m) and area (m²).
    samples: [(Real, Real); SAMPLES],
    /// The number of samples on the stub P→Q (they come first).
    stub_samples: usize,
    /// Pad area (m²).
    pub area: Real,
    body: (Real, Real, Real),
}

/// The water's force on one pad.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PadWater {
    /// Total force on the pad (N), to be applied to the body.
    pub force: Vec2,
    /// Moment about the pseudo-pivot Q of the forces on the link Q→T (N m): bends the pad.
    pub torque_q: Real,
    /// Any sample below the surface.
    pub wet: bool,
    /// Eq. 14's pressure D (Pa): stroke and hydrostatic normal force per wetted area.
    pub pressure: Real,
}

impl Water {
    /// The water of `params`.
    pub fn new(params: &Params) -> Self {
        let r_l = params.r_l;
        let ds = r_l / SAMPLES as Real;
        let area = std::f64::consts::PI * params.r_f * r_l / 2.0;
        let mut samples = [(0.0, 0.0); SAMPLES];
        let mut total = 0.0;
        for (i, s) in samples.iter_mut().enumerate() {
            let along = (i as Real + 0.5) * ds;
            let u = 2.0 * along / r_l - 1.0;
            let chord = 2.0 * params.r_f * (1.0 - u * u).max(0.0).sqrt();
            *s = (along, chord * ds);
            total += chord * ds;
        }
        for s in &mut samples {
            s.1 *= area / total;
        }
        Self {
            rho: params.rho_water,
            edge: (2.0 * params.r_f * params.pad_thickness, params.c_d_edge),
            skin: 0.5 * params.rho_water * 1.328 * params.nu_water.sqrt(),
            inv_sqrt_length: ((2.0 * params.r_f).sqrt().recip(), (2.0 * params.r_t).sqrt().recip()),
            rod: (params.rod_diameter, params.c_d_rod),
            g: params.gravity,
            c_d_star: params.c_d_star,
            c_d_withdraw: params.c_d_withdraw,
            r_f: params.r_f,
            t_seal: params.t_seal_coeff * (params.r_f / params.gravity.max(1e-12)).sqrt(),
            t_seal_tail: params.t_seal_coeff * (params.r_t / params.gravity.max(1e-12)).sqrt(),
            tail_edge: 2.0 * params.r_t * params.pad_thickness,
            stub: (1.0 - params.gamma) * r_l,
            link: params.gamma * r_l,
            stub_samples: samples.iter().take_while(|s| s.0 < (1.0 - params.gamma) * r_l).count(),
            samples,
            area,
            body: (params.robot_length, params.robot_width, params.robot_height),
        }
    }

    /// Force (N) along a wetted element's normal n (bottom → top face): stroke drag on the
    /// bottom face, hydrostatic support (cavity open), and drag on the top face, for an element
    /// of area `area` (m²) at depth `depth` (m) moving at `u_n` = v·n and `v_up` vertically
    /// (m/s). The top face meets water (C_D,w) once the cavity has sealed, or while it moves
    /// into the water without pulling out (`v_up` ≤ 0) — only the pull-out along the open cavity
    /// is free. Shared by every geometry (pads, tail).
    #[inline]
    pub fn sample_push(&self, depth: Real, u_n: Real, v_up: Real, area: Real, open: bool) -> Real {
        let mut push = 0.0;
        if u_n < 0.0 {
            push += self.c_d_star * 0.5 * self.rho * u_n * u_n * area;
        } else if !open || v_up <= 0.0 {
            push -= self.c_d_withdraw * 0.5 * self.rho * u_n * u_n * area;
        }
        if open {
            push += self.c_d_star * self.rho * self.g * depth * area;
        }
        push
    }

    /// Drag (N) on a wetted footpad element of area `area` (m²; `area_fraction` of the whole
    /// pad) moving at `v_t` (speed `speed`) in its own plane (docs/model.md §9.3): laminar skin friction
    /// ½ρ C_f |v|v on its wetted faces (`faces`: 1 with the air cavity open behind it, 2 once
    /// sealed), C_f = 1.328/√Re with Re = |v| L / ν on the pad's length L = 2 r_f (Blasius),
    /// plus the blunt edge's form drag ½ρ C_D,edge A_edge |v|v on its share of the edge
    /// A_edge = 2 r_f × thickness. Returns the force (against `v_t`).
    #[inline]
    pub fn in_plane_drag<V>(&self, v_t: V, speed: Real, area: Real, area_fraction: Real, faces: Real) -> V
    where
        V: std::ops::Mul<Real, Output = V>,
    {
        self.plate_drag(v_t, speed, area, (self.inv_sqrt_length.0, self.edge.0 * area_fraction), faces)
    }

    /// [`Water::in_plane_drag`] of the whole tail pad (area `area`, m²), with its own length
    /// 2 r_t and edge.
    #[inline]
    pub fn tail_in_plane_drag<V>(&self, v_t: V, speed: Real, area: Real, faces: Real) -> V
    where
        V: std::ops::Mul<Real, Output = V>,
    {
        self.plate_drag(v_t, speed, area, (self.inv_sqrt_length.1, self.tail_edge), faces)
    }

    /// Skin friction and edge drag on a plate element: `plate` = (1/√(length along the flow)
    /// (m^-½), edge area (m²)).
    #[inline]
    fn plate_drag<V>(&self, v_t: V, speed: Real, area: Real, plate: (Real, Real), faces: Real) -> V
    where
        V: std::ops::Mul<Real, Output = V>,
    {
        if speed <= 0.0 {
            return v_t * 0.0;
        }
        // ½ρ C_f |v| v with C_f = 1.328 √(ν / (|v| L)): the factor of v is ½ρ 1.328 √(ν|v|/L).
        let skin = self.skin * plate.0 * speed.sqrt() * area * faces;
        let edge = 0.5 * self.rho * self.edge.1 * plate.1 * speed;
        v_t * -(skin + edge)
    }

    /// Cross-flow drag (N) on a wetted rod of length `length` (m) moving at `v_perp` (m/s,
    /// the velocity component normal to its axis): −½ρ C_D d L |v⊥| v⊥ (docs/model.md §9.3).
    #[inline]
    pub fn rod_drag<V>(&self, v_perp: V, speed: Real, length: Real) -> V
    where
        V: std::ops::Mul<Real, Output = V>,
    {
        v_perp * (-0.5 * self.rho * self.rod.1 * self.rod.0 * length * speed)
    }

    /// Slap force (N) along n of a pad entering at `u_n` = v·n < 0 (0 otherwise).
    #[inline]
    pub fn slap_push(&self, u_n: Real) -> Real {
        if u_n < 0.0 {
            8.0 / 3.0 * self.rho * self.r_f * self.r_f * u_n * u_n
        } else {
            0.0
        }
    }

    /// The sample points of a pad: (distance from P along the pad (m), area (m²)).
    pub fn samples(&self) -> &[(Real, Real); SAMPLES] {
        &self.samples
    }

    /// Length of the rigid stub P→Q (m).
    pub fn stub(&self) -> Real {
        self.stub
    }

    /// How many of [`Water::samples`] (the first ones) lie on the stub P→Q.
    pub fn stub_samples(&self) -> usize {
        self.stub_samples
    }

    /// Footpad radius r_f (m).
    pub fn r_f(&self) -> Real {
        self.r_f
    }

    /// Forces on a pad with contact points `pts` (world frame), undeflected direction `phi`
    /// turning at `dphi` (rad/s), deflection `theta_t` at rate `dtheta_t`, in cavity state `cavity`.
    pub fn pad_force(
        &self,
        pts: &PadPoints,
        phi: Real,
        dphi: Real,
        theta_t: Real,
        dtheta_t: Real,
        cavity: Cavity,
    ) -> PadWater {
        let (p, vp) = pts.p;
        let (q, vq) = pts.q;
        // The pad's own normal, bottom face → top face: fixed to the pad, so it turns with a
        // folding pad instead of flipping when the pad passes the vertical.
        let n_stub = dir_perp(phi);
        let n_link = dir_perp(phi + theta_t);
        let (e_stub, e_link) = (dir(phi), dir(phi + theta_t));
        let (w_stub, w_link) = (dir_perp(phi) * dphi, dir_perp(phi + theta_t) * (dphi + dtheta_t));
        let open = cavity.is_open();
        let mut out = PadWater::default();
        let (mut pressure_force, mut wet_area, mut deepest) = (0.0, 0.0, 0.0_f64);
        for &(along, area) in &self.samples {
            let (pos, vel, n, on_link) = if along < self.stub {
                (p + e_stub * along, vp + w_stub * along, n_stub, false)
            } else {
                let l = along - self.stub;
                (q + e_link * l, vq + w_link * l, n_link, true)
            };
            let depth = -pos.y;
            if depth <= 0.0 {
                continue;
            }
            out.wet = true;
            deepest = deepest.max(depth);
            let push = self.sample_push(depth, vel.dot(&n), vel.y, area, open);
            pressure_force += push.max(0.0);
            wet_area += area;
            let f = n * push;
            out.force += f;
            if on_link {
                out.torque_q += cross(pos - q, f);
            }
        }
        if !out.wet {
            return out;
        }
        // Slap at the pad's centre while entering (docs/model.md §5).
        if open && deepest < 0.5 * self.r_f {
            let centre = 0.5 * self.link;
            let v_c = vq + w_link * centre;
            let f = n_link * self.slap_push(v_c.dot(&n_link));
            out.force += f;
            out.torque_q += cross(e_link * centre, f);
        }
        out.pressure = if wet_area > 0.0 { pressure_force / wet_area } else { 0.0 };
        out
    }

    /// Buoyancy and drag on the body box (length × width × height, centred on the COM at
    /// height `y`, moving at `v`): returns the force (N) and the submerged depth of the box (m).
    /// Drag is quadratic with C_D,w on the wetted projections.
    pub fn body_force(&self, y: Real, v: Vec2) -> (Vec2, Real) {
        let (length, width, height) = self.body;
        let depth = (0.5 * height - y).clamp(0.0, height);
        if depth <= 0.0 {
            return (Vec2::zeros(), 0.0);
        }
        let buoyancy = self.rho * self.g * length * width * depth;
        let drag = |u: Real, a: Real| -0.5 * self.rho * self.c_d_withdraw * a * u * u.abs();
        (Vec2::new(drag(v.x, width * depth), buoyancy + drag(v.y, length * width)), depth)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math;
    use crate::model::pad::Pad;

    fn still_pad(depth: Real, phi: Real) -> (Water, PadPoints) {
        let params = Params::default();
        let pad = Pad::new(&params);
        let water = Water::new(&params);
        // A flat pad (phi) whose points all sit at `depth` when phi = 0.
        let pts = pad.points(Vec2::new(0.0, -depth), Vec2::zeros(), phi, 0.0, 0.0, 0.0);
        (water, pts)
    }

    #[test]
    fn areas_add_up_to_the_disk() {
        let w = Water::new(&Params::default());
        let sum: Real = w.samples.iter().map(|s| s.1).sum();
        assert!((sum - std::f64::consts::PI * 0.02 * 0.02).abs() < 1e-12);
    }

    #[test]
    fn a_still_pad_feels_the_hydrostatic_force_with_its_cavity_open() {
        let h = 0.01;
        let (w, pts) = still_pad(h, 0.0);
        let p = Params::default();
        let f = w.pad_force(&pts, 0.0, 0.0, 0.0, 0.0, Cavity::Open { since: 0.0 });
        let expected = p.rho_water * p.gravity * h * p.c_d_star * w.area;
        assert!((f.force.y - expected).abs() / expected < 1e-12, "{} vs {expected}", f.force.y);
        assert!(f.force.x.abs() < 1e-15);
        // Sealed: no support.
        let sealed = w.pad_force(&pts, 0.0, 0.0, 0.0, 0.0, Cavity::Sealed);
        assert_eq!(sealed.force, Vec2::zeros());
    }

    #[test]
    fn stroke_drag_is_quadratic_and_pull_out_free_while_open() {
        let p = Params::default();
        let pad = Pad::new(&p);
        let w = Water::new(&p);
        let at = |vy: Real, cavity| {
            let pts = pad.points(Vec2::new(0.0, -0.05), Vec2::new(0.0, vy), 0.0, 0.0, 0.0, 0.0);
            w.pad_force(&pts, 0.0, 0.0, 0.0, 0.0, cavity).force.y
        };
        let open = Cavity::Open { since: 0.0 };
        let hydro = at(0.0, open);
        let d1 = at(-1.0, open) - hydro;
        let d2 = at(-2.0, open) - hydro;
        assert!((d1 - 0.5 * p.rho_water * p.c_d_star * w.area).abs() < 1e-9);
        assert!((d2 / d1 - 4.0).abs() < 1e-9);
        assert!((at(1.0, open) - hydro).abs() < 1e-12, "pull-out meets no water");
        assert!(at(1.0, Cavity::Sealed) < 0.0, "sealed withdrawal is resisted");
    }

    #[test]
    fn slap_delivers_its_impulse_over_half_a_radius() {
        // A flat pad entering at constant speed u: the slap force integrated over the time to
        // penetrate r_f/2 is (4/3) ρ r_f³ u.
        let p = Params::default();
        let pad = Pad::new(&p);
        let w = Water::new(&p);
        let u = 2.0;
        let t_end = 0.5 * p.r_f / u;
        let n = 20000;
        let mut impulse = 0.0;
        for i in 0..n {
            let t = (i as Real + 0.5) * t_end / n as Real;
            let pts = pad.points(Vec2::new(0.0, -u * t), Vec2::new(0.0, -u), 0.0, 0.0, 0.0, 0.0);
            let total = w.pad_force(&pts, 0.0, 0.0, 0.0, 0.0, Cavity::Open { since: 0.0 }).force.y;
            let no_slap = {
                let stroke = p.c_d_star * 0.5 * p.rho_water * u * u * w.area;
                stroke + p.c_d_star * p.rho_water * p.gravity * u * t * w.area
            };
            impulse += (total - no_slap) * t_end / n as Real;
        }
        let expected = 4.0 / 3.0 * p.rho_water * math::powi(p.r_f, 3) * u;
        assert!((impulse - expected).abs() / expected < 1e-3, "{impulse} vs {expected}");
    }

    #[test]
    fn drag_on_the_tip_bends_the_pad_up() {
        let p = Params::default();
        let pad = Pad::new(&p);
        let w = Water::new(&p);
        let pts = pad.points(Vec2::new(0.0, -0.01), Vec2::new(0.0, -2.0), -0.3, 0.0, 0.0, 0.0);
        let f = w.pad_force(&pts, -0.3, 0.0, 0.0, 0.0, Cavity::Open { since: 0.0 });
        assert!(f.torque_q > 0.0 && f.force.y > 0.0 && f.pressure > 0.0);
    }

    #[test]
    fn cavity_opens_seals_and_dries() {
        let c = Cavity::Dry.advance(true, 1.0, 0.1);
        assert_eq!(c, Cavity::Open { since: 1.0 });
        assert_eq!(c.advance(true, 1.05, 0.1), c);
        assert_eq!(c.advance(true, 1.1, 0.1), Cavity::Sealed);
        assert_eq!(Cavity::Sealed.advance(false, 1.2, 0.1), Cavity::Dry);
        let t_seal = Water::new(&Params::default()).t_seal;
        assert!((t_seal - 0.1032).abs() < 1e-3, "docs/model.md §5: about 0.10 s, got {t_seal}");
    }

    #[test]
    fn the_body_floats_on_its_buoyancy() {
        let p = Params::default();
        let w = Water::new(&p);
        let (f, depth) = w.body_force(0.015 - 0.002, Vec2::zeros());
        assert!((depth - 0.002).abs() < 1e-15);
        assert!((f.y - p.rho_water * p.gravity * 0.3 * 0.125 * 0.002).abs() < 1e-12);
        assert_eq!(w.body_force(0.1, Vec2::new(1.0, -1.0)).0, Vec2::zeros());
    }
}
