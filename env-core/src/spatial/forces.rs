//! The forces of one evaluation of the spatial robot's equations of motion, as they are applied:
//! where each acts ([`ForceSite`]), one force at its world point ([`AppliedForce`]), and the
//! [`ForceSink`] an evaluation hands each force to — nothing while stepping (`()`, compiled
//! away), a list for [`SpatialModel::applied_forces`] (inspection, rendering).
//!
//! [`SpatialModel::applied_forces`]: super::SpatialModel::applied_forces

use crate::math::{Mat3, Vec3};
use crate::model::terrain::Surface;

/// What part of the robot a force of [`SpatialModel::applied_forces`] acts on.
///
/// [`SpatialModel::applied_forces`]: super::SpatialModel::applied_forces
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
/// for [`SpatialModel::applied_forces`](super::SpatialModel::applied_forces).
pub(super) trait ForceSink {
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
