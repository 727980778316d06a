//! The wall and its holds (docs/model.md sections 1 and 3).

use crate::error::{bounded, finite};
use crate::robot::GRAVITY;
use crate::{ModelError, io};
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::Path;

/// Identifier of a hold, unique within its terrain.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(transparent)]
pub struct HoldId(pub u32);

impl std::fmt::Display for HoldId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.0)
    }
}

/// A hold as written in a file: `{ id, x, y, normal_deg }`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HoldSpec {
    /// Unique non-negative id.
    pub id: HoldId,
    /// Position across the slope (m).
    pub x: f64,
    /// Position up the slope (m).
    pub y: f64,
    /// Direction the ledge faces, in the wall plane (degrees; 90 = facing up the slope).
    pub normal_deg: f64,
}

/// A contact point on the wall, with its in-plane normal and tangent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hold {
    /// Its id.
    pub id: HoldId,
    /// Position `p` in the wall frame (m).
    pub pos: Vector2<f64>,
    /// Normal angle `phi` (rad).
    pub normal_angle: f64,
    /// Unit normal `n = u(phi)`: the direction the hold pushes the hand.
    pub normal: Vector2<f64>,
    /// Unit tangent `t = u(phi + 90 deg)`.
    pub tangent: Vector2<f64>,
}

impl Hold {
    /// A hold at `(x, y)` whose normal points at `normal_angle` radians.
    pub fn new(id: HoldId, x: f64, y: f64, normal_angle: f64) -> Hold {
        let (s, c) = normal_angle.sin_cos();
        Hold { id, pos: Vector2::new(x, y), normal_angle, normal: Vector2::new(c, s), tangent: Vector2::new(-s, c) }
    }

    /// The file representation.
    pub fn spec(&self) -> HoldSpec {
        HoldSpec { id: self.id, x: self.pos.x, y: self.pos.y, normal_deg: self.normal_angle.to_degrees() }
    }
}

/// The largest friction coefficient a terrain may have: a friction cone of half-angle 84 degrees. Dry contact
/// between rubber and rock stays below about 1.5; beyond 10 a hold is a bolt, not a friction contact.
pub const MAX_FRICTION: f64 = 10.0;

/// The largest distance of a hold from the origin along either axis (m): 1 km, far more than any wall, and
/// small enough that no sum or product of coordinates in the statics overflows or loses all precision.
pub const MAX_COORDINATE_M: f64 = 1000.0;

/// The most holds a terrain may have.
pub const MAX_HOLDS: usize = 1_000_000;

fn default_incline() -> f64 {
    60.0
}
fn default_friction() -> f64 {
    0.5
}

/// A terrain as written in a file (docs/model.md section 3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TerrainSpec {
    /// Wall incline from the horizontal (degrees; 90 = vertical). Default 60.
    #[serde(default = "default_incline")]
    pub incline_deg: f64,
    /// Coulomb friction coefficient at every hold. Default 0.5.
    #[serde(default = "default_friction")]
    pub friction: f64,
    /// The holds.
    pub holds: Vec<HoldSpec>,
}

/// A validated terrain: incline, friction and holds, with lookup by id.
#[derive(Debug, Clone, PartialEq)]
pub struct Terrain {
    incline: f64,
    /// The incline as given (degrees), so that `spec` gives back exactly what was read.
    incline_deg: f64,
    friction: f64,
    holds: Vec<Hold>,
    index: HashMap<HoldId, usize>,
    /// The holds in columns of [`COLUMN_WIDTH_M`] across the slope: `(column, y, position in holds)` sorted by
    /// column, then `y`. A box query looks at the columns it overlaps, and in each only at the holds whose `y`
    /// lies in range, so its cost follows the holds near the box, not the width of the wall.
    columns: Vec<(i32, f64, u32)>,
}

/// The width (m) of the columns of a terrain's hold index: about the span of a limb, so that the boxes the
/// planners ask for (a stance's reach, about 1.1 m) overlap three or four columns.
pub const COLUMN_WIDTH_M: f64 = 0.5;

/// The index column of `x` (coordinates are within [`MAX_COORDINATE_M`], so it fits an `i32`).
fn column(x: f64) -> i32 {
    (x / COLUMN_WIDTH_M).floor().clamp(i32::MIN as f64, i32::MAX as f64) as i32
}

impl Terrain {
    /// Validates a terrain: finite numbers, incline in `[0, 90]` degrees (overhangs would need adhesion,
    /// which the planar model does not have), friction in `[0, MAX_FRICTION]`, hold coordinates within
    /// [`MAX_COORDINATE_M`] of the origin, normals within +-720 degrees, at most [`MAX_HOLDS`] holds, unique
    /// hold ids.
    pub fn from_spec(spec: &TerrainSpec) -> Result<Terrain, ModelError> {
        const CTX: &str = "terrain";
        finite(CTX, "incline_deg", spec.incline_deg)?;
        if !(0.0..=90.0).contains(&spec.incline_deg) {
            return Err(ModelError::invalid(
                CTX,
                "incline_deg",
                format!("must be between 0 and 90 degrees, got {}", crate::error::show(spec.incline_deg)),
            ));
        }
        finite(CTX, "friction", spec.friction)?;
        if !(0.0..=MAX_FRICTION).contains(&spec.friction) {
            return Err(ModelError::invalid(
                CTX,
                "friction",
                format!("must be in [0, {MAX_FRICTION}], got {}", crate::error::show(spec.friction)),
            ));
        }
        if spec.holds.len() > MAX_HOLDS {
            return Err(ModelError::invalid(
                CTX,
                "holds",
                format!("{} holds, more than the limit of {MAX_HOLDS}", spec.holds.len()),
            ));
        }
        let mut holds = Vec::with_capacity(spec.holds.len());
        let mut index = HashMap::with_capacity(spec.holds.len());
        for (i, h) in spec.holds.iter().enumerate() {
            bounded(CTX, &format!("holds[{i}].x"), h.x, MAX_COORDINATE_M, "m")?;
            bounded(CTX, &format!("holds[{i}].y"), h.y, MAX_COORDINATE_M, "m")?;
            bounded(CTX, &format!("holds[{i}].normal_deg"), h.normal_deg, 720.0, "degrees")?;
            if let Some(prev) = index.insert(h.id, i) {
                return Err(ModelError::invalid(
                    CTX,
                    format!("holds[{i}].id"),
                    format!("duplicate hold id {} (also holds[{prev}])", h.id),
                ));
            }
            holds.push(Hold::new(h.id, h.x, h.y, h.normal_deg.to_radians()));
        }
        let mut columns: Vec<(i32, f64, u32)> =
            holds.iter().enumerate().map(|(i, h)| (column(h.pos.x), h.pos.y, i as u32)).collect();
        columns.sort_unstable_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)).then(a.2.cmp(&b.2)));
        Ok(Terrain {
            incline: spec.incline_deg.to_radians(),
            incline_deg: spec.incline_deg,
            friction: spec.friction,
            holds,
            index,
            columns,
        })
    }

    /// Loads and validates a terrain file (`.ron` or `.json`).
    pub fn load(path: impl AsRef<Path>) -> Result<Terrain, ModelError> {
        let path = path.as_ref();
        let spec: TerrainSpec = io::read_file(path)?;
        Terrain::from_spec(&spec).map_err(|e| e.in_file(path, ""))
    }

    /// The file representation.
    pub fn spec(&self) -> TerrainSpec {
        TerrainSpec {
            incline_deg: self.incline_deg,
            friction: self.friction,
            holds: self.holds.iter().map(Hold::spec).collect(),
        }
    }

    /// The holds inside the box `[min.x, max.x] x [min.y, max.y]`, in terrain order. Costs a binary search per
    /// column of the hold index that the box overlaps and a pass over the holds of those columns whose `y` lies
    /// in range, not a scan of the whole wall. An infinite side is bounded by the wall's own extent.
    pub fn holds_in_box(&self, min: Vector2<f64>, max: Vector2<f64>) -> Vec<&Hold> {
        let mut idx = Vec::new();
        self.hold_indices_in_box(min, max, &mut idx);
        idx.into_iter().map(|i| &self.holds[i as usize]).collect()
    }

    /// [`holds_in_box`](Self::holds_in_box) as indices into [`holds`](Self::holds), ascending, written to
    /// `out` (cleared first). A caller that asks often (the planners' successor rules do, once per node they
    /// expand) keeps one `out` and allocates nothing once it is large enough.
    pub fn hold_indices_in_box(&self, min: Vector2<f64>, max: Vector2<f64>, out: &mut Vec<u32>) {
        out.clear();
        let (Some(first), Some(last)) = (self.columns.first(), self.columns.last()) else { return };
        if !(min.x <= max.x && min.y <= max.y) {
            return;
        }
        let (lo, hi) = (column(min.x).max(first.0), column(max.x).min(last.0));
        let mut at = 0;
        for col in lo..=hi {
            // The first hold of this column at or above `min.y` (columns are sorted, so search from `at` on).
            at += self.columns[at..].partition_point(|&(c, y, _)| c < col || (c == col && y < min.y));
            let Some(&(c, _, _)) = self.columns.get(at) else { break };
            if c > col {
                continue;
            }
            let run = self.columns[at..].iter().take_while(|&&(c, y, _)| c == col && y <= max.y);
            out.extend(run.filter(|&&(_, _, i)| (min.x..=max.x).contains(&self.holds[i as usize].pos.x)).map(|e| e.2));
        }
        out.sort_unstable();
    }

    /// Wall incline `alpha` (rad).
    pub fn incline(&self) -> f64 {
        self.incline
    }
    /// Friction coefficient `mu`.
    pub fn friction(&self) -> f64 {
        self.friction
    }
    /// In-plane gravitational acceleration `g sin(alpha)` (m/s^2), pointing along `-y`.
    pub fn gravity_in_plane(&self) -> f64 {
        GRAVITY * self.incline.sin()
    }
    /// All holds, in file order.
    pub fn holds(&self) -> &[Hold] {
        &self.holds
    }
    /// The hold with id `id`, if any.
    pub fn hold(&self, id: HoldId) -> Option<&Hold> {
        // Terrains usually number their holds 0, 1, 2... in order: then the id is the index, and the planners'
        // inner loops skip the hash lookup.
        match self.holds.get(id.0 as usize) {
            Some(h) if h.id == id => Some(h),
            _ => self.index.get(&id).map(|&i| &self.holds[i]),
        }
    }
    /// Whether a hold with id `id` exists.
    pub fn contains(&self, id: HoldId) -> bool {
        self.index.contains_key(&id)
    }
}

impl Serialize for Terrain {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.spec().serialize(s)
    }
}

impl<'de> Deserialize<'de> for Terrain {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Terrain, D::Error> {
        Terrain::from_spec(&TerrainSpec::deserialize(d)?).map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn terrain(points: &[(f64, f64)]) -> Terrain {
        let holds = points
            .iter()
            .enumerate()
            .map(|(i, &(x, y))| HoldSpec { id: HoldId(i as u32), x, y, normal_deg: 90.0 })
            .collect();
        Terrain::from_spec(&TerrainSpec { incline_deg: 60.0, friction: 0.5, holds }).unwrap()
    }

    proptest! {
        /// The column index answers a box query with exactly the holds a scan of every hold finds, in terrain
        /// order, for boxes inside, across, outside and around the wall (infinite sides included).
        #[test]
        fn box_queries_match_a_scan(
            points in prop::collection::vec((-3.0f64..3.0, -3.0f64..3.0), 0..200),
            a in -4.0f64..4.0, b in -4.0f64..4.0, w in 0.0f64..3.0, h in 0.0f64..3.0, open in 0u8..4,
        ) {
            let t = terrain(&points);
            let mut min = Vector2::new(a, b);
            let mut max = Vector2::new(a + w, b + h);
            if open & 1 == 1 { min.x = f64::NEG_INFINITY; }
            if open & 2 == 2 { max.y = f64::INFINITY; }
            let scan: Vec<HoldId> = t.holds().iter()
                .filter(|h| h.pos.x >= min.x && h.pos.x <= max.x && h.pos.y >= min.y && h.pos.y <= max.y)
                .map(|h| h.id).collect();
            let index: Vec<HoldId> = t.holds_in_box(min, max).iter().map(|h| h.id).collect();
            prop_assert_eq!(index, scan);
        }
    }

    #[test]
    fn holds_on_column_boundaries_are_found() {
        let t = terrain(&[(0.0, 0.0), (0.5, 0.0), (-0.5, 0.0), (1.0, 1.0), (0.5, -1.0)]);
        let ids = |min: (f64, f64), max: (f64, f64)| -> Vec<u32> {
            t.holds_in_box(Vector2::new(min.0, min.1), Vector2::new(max.0, max.1)).iter().map(|h| h.id.0).collect()
        };
        assert_eq!(ids((0.5, 0.0), (0.5, 0.0)), vec![1]);
        assert_eq!(ids((-0.5, -1.0), (1.0, 1.0)), vec![0, 1, 2, 3, 4]);
        assert_eq!(ids((0.1, 0.1), (0.4, 0.9)), Vec::<u32>::new());
        assert_eq!(ids((1.0, 0.0), (0.0, 1.0)), Vec::<u32>::new());
        // The index form clears what its buffer held and gives indices into `holds()`.
        let mut out = vec![7, 7, 7];
        t.hold_indices_in_box(Vector2::new(0.4, -1.0), Vector2::new(1.0, 0.5), &mut out);
        assert_eq!(out, vec![1, 4]);
        t.hold_indices_in_box(Vector2::new(1.0, 0.0), Vector2::new(0.0, 1.0), &mut out);
        assert!(out.is_empty());
    }
}
