//! Render queries of one robot of a batch: env-core's [`RenderState`] as a dict of fresh NumPy
//! arrays, and the robot's track. Computed when asked, never while stepping (see
//! `env_core::render`).

use crate::errors::to_py;
use env_core::batch::Batch;
use env_core::math::Vec3;
use env_core::model::terrain::Surface;
use env_core::render::{LegRender, RenderState};
use env_core::spatial::{ForceSite, LEGS};
use env_core::ModelError;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};

/// Sites of the per-site force resultants, in row order: the legs FL, FR, HL, HR, tail, body.
const SITES: [ForceSite; LEGS + 2] = [
    ForceSite::Leg(0),
    ForceSite::Leg(1),
    ForceSite::Leg(2),
    ForceSite::Leg(3),
    ForceSite::Tail,
    ForceSite::Body,
];

fn site_code(site: ForceSite) -> u8 {
    match site {
        ForceSite::Leg(i) => i as u8,
        ForceSite::Tail => LEGS as u8,
        ForceSite::Body => LEGS as u8 + 1,
    }
}

fn surface_code(surface: Surface) -> u8 {
    match surface {
        Surface::Ground => 0,
        Surface::Water => 1,
    }
}

/// Robot `index` of `batch`, or an `InvalidParameterError` naming `index`.
pub fn robot(batch: &Batch, index: i64) -> PyResult<&env_core::env::RobotState> {
    let n = batch.len();
    usize::try_from(index).ok().filter(|&i| i < n).map(|i| batch.robot(i)).ok_or_else(|| {
        to_py(ModelError::InvalidChoice {
            name: "index".into(),
            value: index.to_string(),
            reason: format!("must be in [0, {n})"),
        })
    })
}

/// Per site (FL, FR, HL, HR, tail, body) the resultant of the forces from `surface` and its
/// point; zero force at the site's reference point (foot joint, tail pad, COM) where none.
fn site_rows(r: &RenderState, surface: Surface) -> Vec<(Vec3, Vec3)> {
    let reference = |site: ForceSite| match site {
        ForceSite::Leg(i) => r.legs[i].foot,
        ForceSite::Tail => r.tail[1],
        ForceSite::Body => r.position,
    };
    SITES.iter().map(|&s| r.resultant(s, surface).unwrap_or((reference(s), Vec3::zeros()))).collect()
}

/// Add `RENDER_FIELDS`: name → `(start, stop, shape)` in `Batch.render_record`'s vector.
pub fn add(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    let fields = PyDict::new(py);
    let mut start = 0;
    for (name, shape) in RECORD_FIELDS {
        let len: usize = shape.iter().product();
        fields.set_item(name, (start, start + len, PyTuple::new(py, shape.iter())?))?;
        start += len;
    }
    m.add("RENDER_FIELDS", fields)
}

/// `points` (rows of 3) as a float64 array of shape `shape`.
fn array<'py>(
    py: Python<'py>,
    points: impl IntoIterator<Item = Vec3>,
    shape: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    let flat: Vec<f64> = points.into_iter().flat_map(|p| [p.x, p.y, p.z]).collect();
    Ok(PyArray1::from_vec(py, flat).reshape(shape)?.into_any())
}

/// The render state as a dict (world frame, SI units; legs FL, FR, HL, HR).
pub fn to_dict<'py>(py: Python<'py>, r: &RenderState) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("t", r.t)?;
    d.set_item("position", array(py, [r.position], &[3])?)?;
    d.set_item("quaternion", PyArray1::from_slice(py, &r.quaternion))?;
    d.set_item("body_center", array(py, [r.body_center], &[3])?)?;
    d.set_item("body_half_size", array(py, [r.body_half_size], &[3])?)?;
    let legs = &r.legs;
    d.set_item("o2", array(py, legs.iter().map(|l| l.o2), &[LEGS, 3])?)?;
    d.set_item("a", array(py, legs.iter().map(|l| l.a), &[LEGS, 3])?)?;
    d.set_item("b", array(py, legs.iter().map(|l| l.b), &[LEGS, 3])?)?;
    d.set_item("o4", array(py, legs.iter().map(|l| l.o4), &[LEGS, 3])?)?;
    d.set_item("foot", array(py, legs.iter().map(|l| l.foot), &[LEGS, 3])?)?;
    d.set_item("pad", array(py, legs.iter().flat_map(|l| l.pad), &[LEGS, 3, 3])?)?;
    let theta: Vec<f64> = legs.iter().map(|l| l.theta).collect();
    d.set_item("pad_theta", PyArray1::from_vec(py, theta))?;
    let psi: Vec<f64> = legs.iter().map(|l| l.crank_angle).collect();
    d.set_item("crank_angle", PyArray1::from_vec(py, psi))?;
    let surfaces: Vec<u8> = legs.iter().map(|l| surface_code(l.surface)).collect();
    d.set_item("foot_surface", PyArray1::from_vec(py, surfaces))?;
    let mut cavity: Vec<u8> = legs.iter().map(|l| l.cavity.code()).collect();
    cavity.push(r.tail_cavity.code());
    d.set_item("cavity", PyArray1::from_vec(py, cavity))?;
    d.set_item("tail", array(py, r.tail, &[2, 3])?)?;
    d.set_item("tail_radius", r.tail_radius)?;
    d.set_item("pad_radius", r.pad_radius)?;
    let k = r.forces.len();
    d.set_item("force_point", array(py, r.forces.iter().map(|f| f.point), &[k, 3])?)?;
    d.set_item("force", array(py, r.forces.iter().map(|f| f.force), &[k, 3])?)?;
    let sites: Vec<u8> = r.forces.iter().map(|f| site_code(f.site)).collect();
    d.set_item("force_site", PyArray1::from_vec(py, sites))?;
    let kinds: Vec<u8> = r.forces.iter().map(|f| surface_code(f.surface)).collect();
    d.set_item("force_surface", PyArray1::from_vec(py, kinds))?;
    for (surface, name) in [(Surface::Ground, "contact"), (Surface::Water, "water")] {
        let rows = site_rows(r, surface);
        d.set_item(format!("{name}_point"), array(py, rows.iter().map(|p| p.0), &[SITES.len(), 3])?)?;
        d.set_item(format!("{name}_force"), array(py, rows.iter().map(|p| p.1), &[SITES.len(), 3])?)?;
    }
    Ok(d)
}

/// The fields of [`record`], in order: name and shape (a scalar has shape `[]`).
pub const RECORD_FIELDS: [(&str, &[usize]); 22] = [
    ("t", &[]),
    ("position", &[3]),
    ("quaternion", &[4]),
    ("body_center", &[3]),
    ("body_half_size", &[3]),
    ("o2", &[LEGS, 3]),
    ("a", &[LEGS, 3]),
    ("b", &[LEGS, 3]),
    ("o4", &[LEGS, 3]),
    ("foot", &[LEGS, 3]),
    ("pad", &[LEGS, 3, 3]),
    ("pad_theta", &[LEGS]),
    ("crank_angle", &[LEGS]),
    ("foot_surface", &[LEGS]),
    ("cavity", &[LEGS + 1]),
    ("tail", &[2, 3]),
    ("tail_radius", &[]),
    ("pad_radius", &[]),
    ("contact_point", &[LEGS + 2, 3]),
    ("contact_force", &[LEGS + 2, 3]),
    ("water_point", &[LEGS + 2, 3]),
    ("water_force", &[LEGS + 2, 3]),
];

/// Length of [`record`].
pub fn record_len() -> usize {
    RECORD_FIELDS.iter().map(|(_, shape)| shape.iter().product::<usize>()).sum()
}

/// The render state's fixed-size fields (all but the raw force list) flattened into one
/// float64 vector in the order of [`RECORD_FIELDS`] (codes as floats): what a recorder
/// stacks, one row per step, without building a dict per step.
pub fn record(r: &RenderState) -> Vec<f64> {
    let mut v = Vec::with_capacity(record_len());
    let xyz = |v: &mut Vec<f64>, p: Vec3| v.extend_from_slice(&[p.x, p.y, p.z]);
    let legs = &r.legs;
    v.push(r.t);
    xyz(&mut v, r.position);
    v.extend_from_slice(&r.quaternion);
    xyz(&mut v, r.body_center);
    xyz(&mut v, r.body_half_size);
    let picks: [fn(&LegRender) -> Vec3; 5] = [|l| l.o2, |l| l.a, |l| l.b, |l| l.o4, |l| l.foot];
    for pick in picks {
        legs.iter().for_each(|l| xyz(&mut v, pick(l)));
    }
    legs.iter().flat_map(|l| l.pad).for_each(|p| xyz(&mut v, p));
    v.extend(legs.iter().map(|l| l.theta));
    v.extend(legs.iter().map(|l| l.crank_angle));
    v.extend(legs.iter().map(|l| surface_code(l.surface) as f64));
    v.extend(legs.iter().map(|l| l.cavity.code() as f64));
    v.push(r.tail_cavity.code() as f64);
    r.tail.iter().for_each(|&p| xyz(&mut v, p));
    v.push(r.tail_radius);
    v.push(r.pad_radius);
    for surface in [Surface::Ground, Surface::Water] {
        let rows = site_rows(r, surface);
        rows.iter().for_each(|p| xyz(&mut v, p.0));
        rows.iter().for_each(|p| xyz(&mut v, p.1));
    }
    debug_assert_eq!(v.len(), record_len());
    v
}

/// The robot's track as a list of `(surface, start_m, end_m)` (the last end may be inf).
pub fn track<'py>(py: Python<'py>, robot: &env_core::env::RobotState) -> PyResult<Bound<'py, PyList>> {
    let rows: Vec<(&str, f64, f64)> =
        robot.terrain().segments().iter().map(|s| (s.surface.name(), s.start, s.end)).collect();
    PyList::new(py, rows)
}
