//! `EnvConfig` ⇄ a Python dict. The dict's keys are the config's field names, which are also the
//! Gymnasium env's keyword arguments: `params`, `options`, `terrain`, `mixed_track`,
//! `control_dt`, `dt`, `reward`, `termination`, `randomization`, `reset_noise`,
//! `initial_freq_hz`, `start_speed`, `reset_clearance`. Parsing starts from `EnvConfig::default()` (the one
//! source of the defaults) and overrides what the dict gives; nested dicts may be partial. A
//! key, type or shape that does not fit is an `InvalidParameterError` naming it
//! (`reward.energy`, `terrain[2]`, …); value ranges are then checked by `EnvConfig::validate`,
//! whose errors name the field the same way.

use crate::errors::to_py;
use env_core::env::{EnvConfig, Randomization, TerrainPreset, UniformRange};
use env_core::model::terrain::Surface;
use env_core::ModelError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

/// The top-level keys, in the order of the Python env's arguments.
pub const KEYS: [&str; 13] = [
    "terrain",
    "mixed_track",
    "control_dt",
    "dt",
    "reward",
    "termination",
    "randomization",
    "reset_noise",
    "initial_freq_hz",
    "start_speed",
    "reset_clearance",
    "params",
    "options",
];

fn bad(name: &str, value: &Bound<'_, PyAny>, reason: &str) -> PyErr {
    let shown = value.repr().map(|r| r.to_string()).unwrap_or_else(|_| "<unprintable>".into());
    to_py(ModelError::InvalidChoice { name: name.to_owned(), value: shown, reason: reason.to_owned() })
}

/// A real number (Python or NumPy int or float; not a bool).
fn number(name: &str, value: &Bound<'_, PyAny>) -> PyResult<f64> {
    let numeric = !value.is_instance_of::<PyBool>()
        && (value.is_instance_of::<PyFloat>()
            || value.is_instance_of::<PyInt>()
            || value.py().import("numbers")?.getattr("Real").and_then(|real| value.is_instance(&real))?);
    if !numeric {
        return Err(bad(name, value, "must be a real number"));
    }
    value.extract::<f64>().map_err(|_| bad(name, value, "must be a real number"))
}

fn boolean(name: &str, value: &Bound<'_, PyAny>) -> PyResult<bool> {
    if value.is_instance_of::<PyBool>() {
        Ok(value.extract::<bool>()?)
    } else {
        Err(bad(name, value, "must be True or False"))
    }
}

/// The items of a list or tuple (not a string).
fn sequence<'py>(name: &str, value: &Bound<'py, PyAny>, what: &str) -> PyResult<Vec<Bound<'py, PyAny>>> {
    if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        value.try_iter()?.collect()
    } else {
        Err(bad(name, value, &format!("must be {what}")))
    }
}

fn range(name: &str, value: &Bound<'_, PyAny>) -> PyResult<UniformRange> {
    let items = sequence(name, value, "a (low, high) pair")?;
    match &items[..] {
        [low, high] => Ok(UniformRange::new(number(name, low)?, number(name, high)?)),
        _ => Err(bad(name, value, "must be a (low, high) pair")),
    }
}

fn dict<'a, 'py>(name: &str, value: &'a Bound<'py, PyAny>) -> PyResult<&'a Bound<'py, PyDict>> {
    value.cast::<PyDict>().map_err(|_| bad(name, value, "must be a dict"))
}

/// Apply `dict`'s entries to the named fields with `set`; an unknown key is an error listing the
/// valid ones.
fn update<T>(
    prefix: &str,
    value: &Bound<'_, PyAny>,
    fields: &mut [(&str, &mut T)],
    set: impl Fn(&str, &Bound<'_, PyAny>) -> PyResult<T>,
) -> PyResult<()> {
    for (key, item) in dict(prefix, value)?.iter() {
        let key_name = key.cast::<PyString>().map_err(|_| bad(prefix, &key, "keys must be strings"))?;
        let key_name = key_name.to_str()?;
        let name = format!("{prefix}.{key_name}");
        match fields.iter_mut().find(|(n, _)| *n == key_name) {
            Some((_, field)) => **field = set(&name, &item)?,
            None => {
                let known: Vec<&str> = fields.iter().map(|(n, _)| *n).collect();
                return Err(bad(&name, &key, &format!("unknown key; expected one of {}", known.join(", "))));
            }
        }
    }
    Ok(())
}

fn terrain(value: &Bound<'_, PyAny>) -> PyResult<TerrainPreset> {
    if let Ok(s) = value.cast::<PyString>() {
        return s.to_str()?.parse::<TerrainPreset>().map_err(to_py);
    }
    let parts = sequence("terrain", value, "'ground', 'water', 'mixed' or a list of (kind, length) pairs")?;
    let mut segments = Vec::with_capacity(parts.len());
    for (i, part) in parts.iter().enumerate() {
        let name = format!("terrain[{i}]");
        let pair = sequence(&name, part, "a (kind, length) pair")?;
        let [kind, length] = &pair[..] else { return Err(bad(&name, part, "must be a (kind, length) pair")) };
        let kind =
            kind.cast::<PyString>().map_err(|_| bad(&name, kind, "kind must be 'ground' or 'water'"))?;
        let surface: Surface = kind.to_str()?.parse().map_err(to_py)?;
        segments.push((surface, number(&name, length)?));
    }
    Ok(TerrainPreset::Segments(segments))
}

/// The config a dict describes (see the module docs); not yet validated.
pub fn from_dict(d: Option<&Bound<'_, PyDict>>) -> PyResult<EnvConfig> {
    let mut c = EnvConfig::default();
    let Some(d) = d else { return Ok(c) };
    // A key given as None keeps its default.
    let get = |key: &str| d.get_item(key).map(|v| v.filter(|v| !v.is_none()));
    for key in d.keys() {
        let name = key.cast::<PyString>().map_err(|_| bad("config", &key, "keys must be strings"))?;
        if !KEYS.contains(&name.to_str()?) {
            return Err(bad(
                name.to_str()?,
                &key,
                &format!("unknown option; expected one of {}", KEYS.join(", ")),
            ));
        }
    }
    if let Some(v) = get("params")? {
        for (key, item) in dict("params", &v)?.iter() {
            let key = key.cast::<PyString>().map_err(|_| bad("params", &key, "keys must be strings"))?;
            let key = key.to_str()?;
            c.params.set(key, number(key, &item)?).map_err(to_py)?;
        }
    }
    if let Some(v) = get("options")? {
        let o = &mut c.options;
        let mut fields = [
            ("locked", &mut o.locked),
            ("tail", &mut o.tail),
            ("body_contact", &mut o.body_contact),
            ("kinematic_cranks", &mut o.kinematic_cranks),
        ];
        update("options", &v, &mut fields, boolean)?;
    }
    if let Some(v) = get("terrain")? {
        c.terrain = terrain(&v)?;
    }
    if let Some(v) = get("mixed_track")? {
        let TerrainPreset::Mixed(track) = &mut c.terrain else {
            return Err(bad("mixed_track", &v, "applies only to terrain='mixed'"));
        };
        let mut fields = [
            ("first_ground", &mut track.first_ground),
            ("water", &mut track.water),
            ("last_ground", &mut track.last_ground),
        ];
        update("mixed_track", &v, &mut fields, range)?;
    }
    for (key, field) in [
        ("control_dt", &mut c.control_dt),
        ("dt", &mut c.dt),
        ("initial_freq_hz", &mut c.initial_freq_hz),
        ("start_speed", &mut c.start_speed),
        ("reset_clearance", &mut c.reset_clearance),
    ] {
        if let Some(v) = get(key)? {
            *field = number(key, &v)?;
        }
    }
    if let Some(v) = get("reward")? {
        let w = &mut c.reward;
        let mut fields = [
            ("forward_speed", &mut w.forward_speed),
            ("energy", &mut w.energy),
            ("attitude", &mut w.attitude),
            ("alive", &mut w.alive),
        ];
        update("reward", &v, &mut fields, number)?;
    }
    if let Some(v) = get("termination")? {
        let t = &mut c.termination;
        let mut fields = [("max_roll", &mut t.max_roll), ("max_pitch", &mut t.max_pitch)];
        update("termination", &v, &mut fields, number)?;
    }
    if let Some(v) = get("randomization")? {
        let r = &mut c.randomization;
        let mut fields = [
            ("ei", &mut r.ei),
            ("k_d", &mut r.k_d),
            ("mu_k", &mut r.mu_k),
            ("robot_mass", &mut r.robot_mass),
            ("c_d_star", &mut r.c_d_star),
        ];
        debug_assert!(fields.iter().map(|f| f.0).eq(Randomization::FIELDS));
        update("randomization", &v, &mut fields, |name, item| {
            if item.is_none() {
                Ok(None)
            } else {
                range(name, item).map(Some)
            }
        })?;
    }
    if let Some(v) = get("reset_noise")? {
        let n = &mut c.reset_noise;
        let mut fields = [
            ("crank_phase", &mut n.crank_phase),
            ("crank_jitter", &mut n.crank_jitter),
            ("yaw", &mut n.yaw),
            ("velocity", &mut n.velocity),
            ("height", &mut n.height),
        ];
        update("reset_noise", &v, &mut fields, number)?;
    }
    Ok(c)
}

/// `EnvConfig::validate`, with the mixed track's ranges named by their key `mixed_track.*`.
pub fn validate(c: &EnvConfig) -> PyResult<()> {
    match c.validate() {
        Ok(_) => Ok(()),
        Err(ModelError::InvalidOption { name, value, reason }) if name.starts_with("terrain.mixed.") => {
            let name = name.replacen("terrain.mixed.", "mixed_track.", 1);
            Err(to_py(ModelError::InvalidOption { name, value, reason }))
        }
        Err(e) => Err(to_py(e)),
    }
}

fn pair(py: Python<'_>, r: &UniformRange) -> PyResult<Py<PyAny>> {
    Ok((r.low, r.high).into_pyobject(py)?.into_any().unbind())
}

/// The dict of `c`, every key present (the inverse of [`from_dict`]).
pub fn to_dict<'py>(py: Python<'py>, c: &EnvConfig) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    match &c.terrain {
        TerrainPreset::Ground => d.set_item("terrain", "ground")?,
        TerrainPreset::Water => d.set_item("terrain", "water")?,
        TerrainPreset::Mixed(_) => d.set_item("terrain", "mixed")?,
        TerrainPreset::Segments(parts) => {
            let kinds: Vec<(&str, f64)> = parts
                .iter()
                .map(|(s, l)| (if *s == Surface::Water { "water" } else { "ground" }, *l))
                .collect();
            d.set_item("terrain", kinds)?
        }
    }
    if let TerrainPreset::Mixed(track) = &c.terrain {
        let mixed = PyDict::new(py);
        mixed.set_item("first_ground", pair(py, &track.first_ground)?)?;
        mixed.set_item("water", pair(py, &track.water)?)?;
        mixed.set_item("last_ground", pair(py, &track.last_ground)?)?;
        d.set_item("mixed_track", mixed)?;
    } else {
        d.set_item("mixed_track", py.None())?;
    }
    d.set_item("control_dt", c.control_dt)?;
    d.set_item("dt", c.dt)?;
    let w = &c.reward;
    let reward = PyDict::new(py);
    reward.set_item("forward_speed", w.forward_speed)?;
    reward.set_item("energy", w.energy)?;
    reward.set_item("attitude", w.attitude)?;
    reward.set_item("alive", w.alive)?;
    d.set_item("reward", reward)?;
    let termination = PyDict::new(py);
    termination.set_item("max_roll", c.termination.max_roll)?;
    termination.set_item("max_pitch", c.termination.max_pitch)?;
    d.set_item("termination", termination)?;
    let randomization = PyDict::new(py);
    for (name, r) in Randomization::FIELDS.iter().zip(c.randomization.ranges()) {
        match r {
            Some(r) => randomization.set_item(*name, pair(py, &r)?)?,
            None => randomization.set_item(*name, py.None())?,
        }
    }
    d.set_item("randomization", randomization)?;
    let n = &c.reset_noise;
    let noise = PyDict::new(py);
    noise.set_item("crank_phase", n.crank_phase)?;
    noise.set_item("crank_jitter", n.crank_jitter)?;
    noise.set_item("yaw", n.yaw)?;
    noise.set_item("velocity", n.velocity)?;
    noise.set_item("height", n.height)?;
    d.set_item("reset_noise", noise)?;
    d.set_item("initial_freq_hz", c.initial_freq_hz)?;
    d.set_item("start_speed", c.start_speed)?;
    d.set_item("reset_clearance", c.reset_clearance)?;
    let params = PyDict::new(py);
    for (name, v) in c.params.to_pairs() {
        params.set_item(name, v)?;
    }
    d.set_item("params", params)?;
    let options = PyDict::new(py);
    options.set_item("locked", c.options.locked)?;
    options.set_item("tail", c.options.tail)?;
    options.set_item("body_contact", c.options.body_contact)?;
    options.set_item("kinematic_cranks", c.options.kinematic_cranks)?;
    d.set_item("options", options)?;
    Ok(d)
}

/// Every default of the environment (`EnvConfig::default()`), as the dict the batch reads.
#[pyfunction]
pub fn default_env_config(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    to_dict(py, &EnvConfig::default())
}
