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
    /// `(x, position in holds)` sorted by `x`: range queries on large walls without a scan of every hold.
    by_x: Vec<(f64, u32)>,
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
        let mut by_x: Vec<(f64, u32)> = holds.iter().enumerate().map(|(i, h)| (h.pos.x, i as u32)).collect();
        by_x.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        Ok(Terrain {
            incline: spec.incline_deg.to_radians(),
            incline_deg: spec.incline_deg,
            friction: spec.friction,
            holds,
            index,
            by_x,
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

    /// The holds inside the box `[min.x, max.x] x [min.y, max.y]`, in terrain order. Costs a binary search
    /// and a pass over the holds whose `x` lies in range, not a scan of the whole wall.
    pub fn holds_in_box(&self, min: Vector2<f64>, max: Vector2<f64>) -> Vec<&Hold> {
        if !(min.x <= max.x && min.y <= max.y) {
            return Vec::new();
        }
        let start = self.by_x.partition_point(|&(x, _)| x < min.x);
        let mut idx: Vec<u32> = self.by_x[start..]
            .iter()
            .take_while(|&&(x, _)| x <= max.x)
            .filter(|&&(_, i)| (min.y..=max.y).contains(&self.holds[i as usize].pos.y))
            .map(|&(_, i)| i)
            .collect();
        idx.sort_unstable();
        idx.into_iter().map(|i| &self.holds[i as usize]).collect()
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
