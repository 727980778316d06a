//! What a model sees: a transition's canonical features and the [`Wall`] it is on ([`Input`]), and the
//! feature maps that turn them into a model's inputs, with standardisation.

use crate::encoding::{FEATURE_DIM, Features};
use serde::{Deserialize, Serialize};

/// The physics of the wall a transition is on: what a wall-conditioned model takes besides the geometry.
///
/// By the model (docs/model.md sections 1 and 4), the incline enters feasibility only through
/// `sin(incline)`, which scales the weight that loads the holds and joints against the torque limits, and the
/// friction through the width of every hold's friction cone.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Wall {
    /// Incline from the horizontal (degrees, `[0, 90]`).
    pub incline_deg: f64,
    /// Coulomb friction coefficient at every hold.
    pub friction: f64,
}

impl Wall {
    /// The wall of `terrain`.
    pub fn of(terrain: &clamber_model::Terrain) -> Wall {
        Wall { incline_deg: terrain.incline().to_degrees(), friction: terrain.friction() }
    }
}

impl std::fmt::Display for Wall {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "incline {} degrees, friction {}", self.incline_deg, self.friction)
    }
}

/// The robot's dimensions, masses and torque limits: what a robot-conditioned model reads besides the
/// geometry and the wall. The rest of a robot (hip angles, link radius, joint limits) is fixed by the model's
/// robot (`ModelFile::robot`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Body {
    /// Chassis radius (m).
    pub chassis_radius: f64,
    /// `[L1, L2]` (m).
    pub link_lengths: [f64; 2],
    /// Chassis mass (kg).
    pub chassis_mass: f64,
    /// Mass of each link (kg).
    pub link_mass: f64,
    /// `[hip, elbow]` torque limits (N m); 0 for a robot without them (which no robot-conditioned model serves).
    pub torque_limits: [f64; 2],
}

impl Body {
    /// The body of `robot`.
    pub fn of(robot: &clamber_model::RobotSpec) -> Body {
        Body {
            chassis_radius: robot.chassis_radius,
            link_lengths: robot.link_lengths,
            chassis_mass: robot.chassis_mass,
            link_mass: robot.link_mass,
            torque_limits: robot.torque_limits.unwrap_or([0.0; 2]),
        }
    }
}

/// One query of a model: the canonical features of a transition, the wall it is on and the robot's body.
/// Models whose feature map ignores the wall or the body ([`FeatureMap::Raw`], [`FeatureMap::Geometric`])
/// read only what their map reads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Input {
    /// The canonical features (docs/learning.md, "Encoding").
    pub features: Features,
    /// The wall.
    pub wall: Wall,
    /// The robot's body.
    pub body: Body,
}

/// How canonical features become model inputs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum FeatureMap {
    /// The 9 canonical features as they are (the paper's parameterisation).
    Raw,
    /// Per shared hold: `dx, dy, cos n, sin n` (no wrap-around at downward normals), plus the distance of
    /// each shared hold from the free hold and the three distances between shared holds (what reach
    /// depends on): 18 inputs.
    Geometric,
    /// [`Geometric`](Self::Geometric), then the wall: `sin(incline)` and the friction coefficient: 20 inputs.
    /// A model with this map serves every wall of its training range.
    GeometricWall,
    /// [`GeometricWall`](Self::GeometricWall), then the robot's body: chassis radius, the two link lengths,
    /// chassis and link mass, the two torque limits, and the two load ratios `M g sin(incline) (L1 + L2) /
    /// tau` (hip, elbow) that torque feasibility turns on: 29 inputs. A model with this map serves every
    /// robot and wall of its training ranges.
    GeometricWallBody,
}

impl FeatureMap {
    /// Number of inputs the map produces.
    pub fn dim(self) -> usize {
        match self {
            FeatureMap::Raw => FEATURE_DIM,
            FeatureMap::Geometric => 18,
            FeatureMap::GeometricWall => 20,
            FeatureMap::GeometricWallBody => 29,
        }
    }

    /// Whether the map reads the wall (so that a model with it serves more than one wall).
    pub fn reads_wall(self) -> bool {
        matches!(self, FeatureMap::GeometricWall | FeatureMap::GeometricWallBody)
    }

    /// Whether the map reads the robot's body (so that a model with it serves more than one robot).
    pub fn reads_body(self) -> bool {
        matches!(self, FeatureMap::GeometricWallBody)
    }

    /// Writes the inputs of `x` into `out` (length [`dim`](Self::dim)).
    #[inline]
    pub fn apply(self, x: &Input, out: &mut [f64]) {
        let f = &x.features;
        match self {
            FeatureMap::Raw => out[..FEATURE_DIM].copy_from_slice(f),
            FeatureMap::Geometric | FeatureMap::GeometricWall | FeatureMap::GeometricWallBody => {
                let p = |k: usize| (f[3 * k], f[3 * k + 1]);
                for k in 0..3 {
                    let (x, y) = p(k);
                    let (s, c) = f[3 * k + 2].sin_cos();
                    out[4 * k] = x;
                    out[4 * k + 1] = y;
                    out[4 * k + 2] = c;
                    out[4 * k + 3] = s;
                    out[12 + k] = (x * x + y * y).sqrt();
                }
                for (i, (a, b)) in [(0, 1), (1, 2), (0, 2)].into_iter().enumerate() {
                    let (pa, pb) = (p(a), p(b));
                    out[15 + i] = ((pa.0 - pb.0).powi(2) + (pa.1 - pb.1).powi(2)).sqrt();
                }
                if self.reads_wall() {
                    out[18] = x.wall.incline_deg.to_radians().sin();
                    out[19] = x.wall.friction;
                }
                if self.reads_body() {
                    let b = &x.body;
                    let [l1, l2] = b.link_lengths;
                    out[20] = b.chassis_radius;
                    out[21] = l1;
                    out[22] = l2;
                    out[23] = b.chassis_mass;
                    out[24] = b.link_mass;
                    out[25] = b.torque_limits[0];
                    out[26] = b.torque_limits[1];
                    let load = (b.chassis_mass + 8.0 * b.link_mass) * 9.81 * out[18] * (l1 + l2);
                    out[27] = load / b.torque_limits[0].max(1e-9);
                    out[28] = load / b.torque_limits[1].max(1e-9);
                }
            }
        }
    }
}

/// A feature map followed by per-input standardisation `(v - mean) / std`, fitted on training data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Preprocess {
    /// The map.
    pub map: FeatureMap,
    /// Per-input mean.
    pub mean: Vec<f64>,
    /// Per-input standard deviation (never 0).
    pub std: Vec<f64>,
}

/// The largest input dimension of any feature map (stack buffers).
pub const MAX_INPUTS: usize = 29;

impl Preprocess {
    /// Fits the standardisation of `map` on `data`.
    pub fn fit(map: FeatureMap, data: &[Input]) -> Preprocess {
        let d = map.dim();
        let mut mean = vec![0.0; d];
        let mut sq = vec![0.0; d];
        let mut buf = [0.0; MAX_INPUTS];
        for f in data {
            map.apply(f, &mut buf);
            for i in 0..d {
                mean[i] += buf[i];
                sq[i] += buf[i] * buf[i];
            }
        }
        let n = data.len().max(1) as f64;
        let std = (0..d)
            .map(|i| {
                let m = mean[i] / n;
                let v = (sq[i] / n - m * m).max(0.0).sqrt();
                if v > 1e-12 { v } else { 1.0 }
            })
            .collect();
        for m in &mut mean {
            *m /= n;
        }
        Preprocess { map, mean, std }
    }

    /// Checks a deserialised preprocessing: one finite mean and one finite positive standard deviation per
    /// input of the map. `what` names the field in the error (e.g. `model.Mlp.pre`).
    pub fn validate(&self, what: &str) -> Result<(), String> {
        let d = self.dim();
        for (name, v) in [("mean", &self.mean), ("std", &self.std)] {
            if v.len() != d {
                return Err(format!(
                    "{what}.{name}: {} values, but the {:?} feature map has {d} inputs",
                    v.len(),
                    self.map
                ));
            }
        }
        if let Some(i) = self.mean.iter().position(|m| !m.is_finite()) {
            return Err(format!("{what}.mean[{i}]: must be a finite number, got {}", self.mean[i]));
        }
        if let Some(i) = self.std.iter().position(|s| !(s.is_finite() && *s > 0.0)) {
            return Err(format!("{what}.std[{i}]: must be a finite positive number, got {}", self.std[i]));
        }
        Ok(())
    }

    /// Input dimension.
    pub fn dim(&self) -> usize {
        self.map.dim()
    }

    /// Standardised inputs of `x` into `out`.
    #[inline]
    pub fn apply(&self, x: &Input, out: &mut [f64]) {
        self.map.apply(x, out);
        for i in 0..self.dim() {
            out[i] = (out[i] - self.mean[i]) / self.std[i];
        }
    }
}
