//! The terrain: segments along x of level ground or water, both with their surface at height 0
//! (y = 0 in the planar model, z = 0 in the spatial one). Owns the description (`ground`,
//! `water`, or a list of `(kind, length)` segments starting at x = 0) and the queries the models
//! make: the surface under a point, and the distance to the next transition and its kind (from
//! which the spatial robot builds its beaches, docs/model.md §9.5).
//!
//! Before the first segment the first kind extends to −∞; after the last, the last kind extends
//! to +∞ (a track's "end" is [`Terrain::length`]).

use crate::error::ModelError;
use crate::math::Real;

/// What a point of the surface is made of.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Surface {
    /// Level ground with the Params friction law (Eqs. 8–10).
    Ground,
    /// Water (Eq. 14, docs/model.md §5).
    Water,
}

impl Surface {
    /// Lower-case name (`"ground"` or `"water"`).
    pub fn name(self) -> &'static str {
        match self {
            Surface::Ground => "ground",
            Surface::Water => "water",
        }
    }
}

impl std::str::FromStr for Surface {
    type Err = ModelError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "ground" => Ok(Surface::Ground),
            "water" => Ok(Surface::Water),
            other => {
                Err(ModelError::Terrain(format!("unknown surface `{other}` (expected ground or water)")))
            }
        }
    }
}

/// One stretch of the track.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// Its surface.
    pub surface: Surface,
    /// Where it starts (m).
    pub start: Real,
    /// Where it ends (m).
    pub end: Real,
}

/// Segments along x from x = 0.
#[derive(Debug, Clone, PartialEq)]
pub struct Terrain {
    segments: Vec<Segment>,
}

impl Default for Terrain {
    fn default() -> Self {
        Self::uniform(Surface::Ground)
    }
}

impl Terrain {
    /// One surface everywhere.
    pub fn uniform(surface: Surface) -> Self {
        Self { segments: vec![Segment { surface, start: 0.0, end: Real::INFINITY }] }
    }

    /// Consecutive segments `(surface, length_m)` from x = 0; adjacent segments of the same
    /// kind merge. Lengths must be finite and > 0.
    pub fn from_segments(parts: &[(Surface, Real)]) -> Result<Self, ModelError> {
        let mut terrain = Self { segments: Vec::with_capacity(parts.len()) };
        terrain.set_segments(parts)?;
        Ok(terrain)
    }

    /// Replace the segments by `parts`, as [`Terrain::from_segments`] builds them, reusing this
    /// terrain's storage: no allocation when it already holds `parts.len()` segments' room (an
    /// episode's track is redrawn this way at every reset). On error `self` is unchanged.
    pub fn set_segments(&mut self, parts: &[(Surface, Real)]) -> Result<(), ModelError> {
        if parts.is_empty() {
            return Err(ModelError::Terrain("a terrain needs at least one segment".into()));
        }
        if let Some((i, &(_, length))) =
            parts.iter().enumerate().find(|(_, &(_, length))| !(length.is_finite() && length > 0.0))
        {
            return Err(ModelError::Terrain(format!(
                "segment {i} has length {length}; it must be finite and > 0"
            )));
        }
        let segments = &mut self.segments;
        segments.clear();
        let mut x = 0.0;
        for &(surface, length) in parts {
            match segments.last_mut() {
                Some(last) if last.surface == surface => last.end += length,
                _ => segments.push(Segment { surface, start: x, end: x + length }),
            }
            x += length;
        }
        Ok(())
    }

    /// Bytes of segment storage this terrain holds on the heap.
    pub fn heap_bytes(&self) -> usize {
        self.segments.capacity() * std::mem::size_of::<Segment>()
    }

    /// The segments, in order.
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// End of the last segment (m); +∞ for a uniform terrain.
    pub fn length(&self) -> Real {
        self.segments.last().map_or(Real::INFINITY, |s| s.end)
    }

    fn index_at(&self, x: Real) -> usize {
        // Segments are few (a handful): a linear scan beats a binary search here.
        self.segments.iter().position(|s| x < s.end).unwrap_or(self.segments.len() - 1)
    }

    /// The surface under the point at `x` (m).
    #[inline]
    pub fn surface_at(&self, x: Real) -> Surface {
        if self.segments.len() == 1 {
            return self.segments[0].surface;
        }
        self.segments[self.index_at(x)].surface
    }

    /// Distance (m) from `x` to the next change of surface ahead (+x) and the surface after it,
    /// or `None` if the surface does not change ahead.
    pub fn next_transition(&self, x: Real) -> Option<(Real, Surface)> {
        let i = self.index_at(x);
        let next = self.segments.get(i + 1)?;
        Some(((self.segments[i].end - x).max(0.0), next.surface))
    }

    /// The surface under `x` and, in one look-up, the nearest edge of its segment (which borders
    /// the other surface): its distance (m) and the direction (±1 along x) that leads out
    /// through it; `None` on a uniform terrain. Over ground that edge is a bank (or, when the
    /// shore slopes, where the beach begins); over water it is the shoreline, from which the bed
    /// descends (docs/model.md §9.5).
    #[inline]
    pub fn locate(&self, x: Real) -> (Surface, Option<(Real, Real)>) {
        if self.segments.len() == 1 {
            return (self.segments[0].surface, None);
        }
        let i = self.index_at(x);
        let seg = &self.segments[i];
        // Adjacent segments differ in kind (same kinds merge), so any neighbour borders it.
        let behind = (i > 0).then(|| ((x - seg.start).max(0.0), -1.0));
        let ahead = (i + 1 < self.segments.len()).then(|| ((seg.end - x).max(0.0), 1.0));
        let edge = match (behind, ahead) {
            (Some(b), Some(a)) => Some(if b.0 <= a.0 { b } else { a }),
            (b, a) => b.or(a),
        };
        (seg.surface, edge)
    }

    /// Whether any segment is water.
    pub fn has_water(&self) -> bool {
        self.segments.iter().any(|s| s.surface == Surface::Water)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn queries_on_a_mixed_track() {
        let t =
            Terrain::from_segments(&[(Surface::Ground, 1.0), (Surface::Water, 2.0), (Surface::Ground, 0.5)])
                .unwrap();
        assert_eq!(t.length(), 3.5);
        assert_eq!(t.surface_at(-1.0), Surface::Ground);
        assert_eq!(t.surface_at(0.99), Surface::Ground);
        assert_eq!(t.surface_at(1.0), Surface::Water);
        assert_eq!(t.surface_at(2.9), Surface::Water);
        assert_eq!(t.surface_at(10.0), Surface::Ground);
        let (d, s) = t.next_transition(0.25).unwrap();
        assert!((d - 0.75).abs() < 1e-12 && s == Surface::Water);
        let (d, s) = t.next_transition(1.5).unwrap();
        assert!((d - 1.5).abs() < 1e-12 && s == Surface::Ground);
        assert_eq!(t.next_transition(3.2), None);
    }

    #[test]
    fn locate_finds_the_surface_and_its_nearest_edge() {
        let t =
            Terrain::from_segments(&[(Surface::Ground, 1.0), (Surface::Water, 2.0), (Surface::Ground, 1.0)])
                .unwrap();
        // Over ground: the bank ahead, and behind on the far side.
        assert_eq!(t.locate(0.9), (Surface::Ground, Some((0.09999999999999998, 1.0))));
        let (surface, edge) = t.locate(3.2);
        let (d, out) = edge.unwrap();
        assert!(surface == Surface::Ground && (d - 0.2).abs() < 1e-12 && out == -1.0);
        // Over water: the nearer shoreline, and the way out of the water onto it.
        let (surface, edge) = t.locate(1.5);
        let (d, out) = edge.unwrap();
        assert!(surface == Surface::Water && (d - 0.5).abs() < 1e-12 && out == -1.0);
        let (d, out) = t.locate(2.75).1.unwrap();
        assert!((d - 0.25).abs() < 1e-12 && out == 1.0);
        assert_eq!(Terrain::uniform(Surface::Ground).locate(0.5), (Surface::Ground, None));
        assert_eq!(Terrain::uniform(Surface::Water).locate(0.5), (Surface::Water, None));
    }

    #[test]
    fn same_kind_segments_merge_and_bad_lengths_fail() {
        let t = Terrain::from_segments(&[(Surface::Water, 1.0), (Surface::Water, 2.0)]).unwrap();
        assert_eq!(t.segments().len(), 1);
        assert!(Terrain::from_segments(&[(Surface::Water, -1.0)]).is_err());
        assert!(Terrain::from_segments(&[(Surface::Water, f64::NAN)]).is_err());
        assert!(Terrain::from_segments(&[]).is_err());
        assert!("lava".parse::<Surface>().is_err());
    }

    #[test]
    fn set_segments_rebuilds_in_place_and_keeps_the_old_track_on_error() {
        let mut t = Terrain::from_segments(&[(Surface::Ground, 1.0), (Surface::Water, 2.0)]).unwrap();
        let bytes = t.heap_bytes();
        t.set_segments(&[(Surface::Water, 0.5), (Surface::Ground, 0.25)]).unwrap();
        assert_eq!(t.heap_bytes(), bytes, "storage reused");
        assert_eq!(t.length(), 0.75);
        assert_eq!(t.surface_at(0.1), Surface::Water);
        assert!(t.set_segments(&[(Surface::Water, 1.0), (Surface::Ground, 0.0)]).is_err());
        assert_eq!(t.length(), 0.75, "unchanged after an error");
    }
}
