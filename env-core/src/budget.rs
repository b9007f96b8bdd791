//! The memory one request may allocate, checked before anything is allocated.
//!
//! A request — a planar run, a Floquet analysis, a sweep, a stability map, a batch of robots —
//! whose size the caller picks (a duration, a number of periods, of cells, of robots) first
//! estimates what it will hold at once and refuses with [`ModelError::TooLarge`], naming the
//! argument, when that exceeds [`MAX_REQUEST_BYTES`]. An allocation that fails aborts the
//! process (Rust's allocator cannot report it), which takes a Python interpreter or a Ray
//! worker down with it; a typed error does not.
//!
//! ```
//! use env_core::budget::{check, MAX_REQUEST_BYTES};
//! use env_core::ModelError;
//!
//! assert!(check("n", 10, 1e3, || "ten rows".into()).is_ok());
//! let e = check("n", 1e9, 64e9, || "1e9 rows of 64 bytes".into()).unwrap_err();
//! assert!(matches!(e, ModelError::TooLarge { ref name, .. } if name == "n"));
//! assert!(e.to_string().starts_with("`n` = 1000000000 needs 64.0 GB of memory (1e9 rows"), "{e}");
//! assert_eq!(MAX_REQUEST_BYTES, 2 << 30);
//! ```

use crate::error::ModelError;
use crate::math::Real;

/// The most memory one request may hold (bytes): 2 GiB.
///
/// A fixed cap, not a fraction of the machine's memory, so that a request is accepted or
/// refused alike on every machine — a laptop, a CI runner, a Ray worker whose container limit
/// the process cannot see — and a sweep that passes here passes on the cluster too (a
/// fraction of the free memory would make the same command fail on one node and not another,
/// or after another job started). 2 GiB is far above every default request (a 4 s planar run
/// holds 11 MB, a Fig. 13 map 0.4 MB, a batch of 1024 robots 8 MB) — it admits a planar run of
/// 13 min at the default step (46 min keeping few samples), a Floquet transient of 6.7e6
/// periods, 266 000 robots — and still leaves room for one request per core of a small machine:
/// the sweeps run their cells in parallel, one request per worker thread at a time, each
/// checked on its own.
pub const MAX_REQUEST_BYTES: u64 = 2 << 30;

/// `bytes` in decimal units with three significant digits: `640 B`, `25.6 GB`.
pub fn shown(bytes: Real) -> String {
    let units = [(1e12, "TB"), (1e9, "GB"), (1e6, "MB"), (1e3, "kB")];
    match units.iter().find(|(size, _)| bytes >= *size) {
        Some(&(size, unit)) if bytes / size >= 100.0 => format!("{:.0} {unit}", bytes / size),
        Some(&(size, unit)) if bytes / size >= 10.0 => format!("{:.1} {unit}", bytes / size),
        Some(&(size, unit)) => format!("{:.2} {unit}", bytes / size),
        None => format!("{bytes:.0} B"),
    }
}

/// `Ok` if a request of `bytes` fits in [`MAX_REQUEST_BYTES`]; else [`ModelError::TooLarge`]
/// naming the argument `name` = `value` that sized it, with `what` (called only then) saying
/// what the bytes are for. `bytes` is a float so that no size computation overflows; NaN is
/// refused.
pub fn check(
    name: &str,
    value: impl std::fmt::Display,
    bytes: Real,
    what: impl FnOnce() -> String,
) -> Result<(), ModelError> {
    if bytes <= MAX_REQUEST_BYTES as Real {
        return Ok(());
    }
    let value = value.to_string();
    Err(ModelError::TooLarge { name: name.to_owned(), value, what: what(), bytes, limit: MAX_REQUEST_BYTES })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_are_shown_in_decimal_units() {
        assert_eq!(shown(640.0), "640 B");
        assert_eq!(shown(25.6e9), "25.6 GB");
        assert_eq!(shown(MAX_REQUEST_BYTES as Real), "2.15 GB");
        assert_eq!(shown(123.4e6), "123 MB");
    }

    #[test]
    fn the_limit_itself_is_accepted() {
        assert!(check("n", 1, MAX_REQUEST_BYTES as Real, String::new).is_ok());
        assert!(check("n", 1, MAX_REQUEST_BYTES as Real + 1.0, String::new).is_err());
        assert!(check("n", 1, Real::INFINITY, String::new).is_err());
        assert!(check("n", 1, Real::NAN, String::new).is_err());
    }
}
