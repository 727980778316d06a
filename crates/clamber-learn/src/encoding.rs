//! The canonical 9-D encoding of a transition (docs/model.md section 7).
//!
//! A transition between a 3-hold stance and an adjacent 4-hold stance is fixed by the 4-hold stance's holds,
//! each with its limb, and by which limb is free. The encoding:
//!
//! 1. **Cyclic relabelling.** The limbs are identical and evenly spaced, so turning the chassis by one hip
//!    spacing relabels limb `i` as limb `i - f`: the free limb becomes limb 0.
//! 2. **Translation.** Positions are taken relative to the free limb's hold.
//! 3. **Free normal dropped.** The free hold carries no force.
//! 4. **Normals** are written `wrap(phi - 90 deg)` in radians: 0 for a ledge facing up the slope, +-pi facing
//!    down (where the angle wraps, and where holds carry almost nothing).
//! 5. **Mirror.** `x -> -x` reverses the limb order: with the free limb at 0, limbs 1 and 3 swap, x and the
//!    normal features change sign. Of a point and its mirror twin the canonical one has
//!    `dx_1 + dx_2 + dx_3 >= 0` (ties broken lexicographically).
//!
//! Features: `[dx_1, dy_1, n_1, dx_2, dy_2, n_2, dx_3, dy_3, n_3]` (metres, metres, radians), limbs after
//! relabelling. Rotation is not a symmetry: gravity fixes "down".

use clamber_model::{NUM_LIMBS, Robot, wrap_angle};
use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_PI_2;

/// Number of features.
pub const FEATURE_DIM: usize = 9;

/// A feature vector.
pub type Features = [f64; FEATURE_DIM];

/// A transition as four holds, one per limb, and the free limb (whose hold carries no force).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Transition {
    /// `holds[i] = [x, y, normal angle (rad)]` of limb `i`'s hold in the 4-hold stance.
    pub holds: [[f64; 3]; NUM_LIMBS],
    /// The limb that is free in the 3-hold stance.
    pub free_limb: usize,
}

impl Transition {
    /// The transition's holds as a terrain (hold `i` is limb `i`'s, with id `i`), for sampling or checking it.
    pub fn terrain(
        &self,
        incline_deg: f64,
        friction: f64,
    ) -> Result<clamber_model::Terrain, clamber_model::ModelError> {
        let holds = (0..NUM_LIMBS)
            .map(|i| clamber_model::HoldSpec {
                id: clamber_model::HoldId(i as u32),
                x: self.holds[i][0],
                y: self.holds[i][1],
                normal_deg: self.holds[i][2].to_degrees(),
            })
            .collect();
        clamber_model::Terrain::from_spec(&clamber_model::TerrainSpec { incline_deg, friction, holds })
    }
}

/// Why an encoder cannot be built for a robot.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EncodingError {
    /// The limbs are not evenly spaced, so the free limb cannot be relabelled to limb 0.
    #[error("robot `{0}`: hips are not evenly spaced, so the canonical encoding's cyclic relabelling does not apply")]
    NotCyclic(String),
}

/// Encodes transitions for one robot. Built from the robot so that the mirror fold is applied only when the
/// robot is mirror-symmetric.
#[derive(Debug, Clone, PartialEq)]
pub struct Encoder {
    /// Limb permutation of the mirror followed by the shift that puts the free limb back at 0; `None` when the
    /// robot is not mirror-symmetric.
    mirror: Option<[usize; NUM_LIMBS]>,
}

impl Encoder {
    /// The encoder for `robot`, which must have evenly spaced hips.
    pub fn new(robot: &Robot) -> Result<Encoder, EncodingError> {
        if !robot.is_cyclically_symmetric() {
            return Err(EncodingError::NotCyclic(robot.name().to_owned()));
        }
        let mirror = robot.is_mirror_symmetric().then(|| {
            let psi = robot.hip_angles();
            let m: [usize; NUM_LIMBS] = std::array::from_fn(|i| {
                (0..NUM_LIMBS)
                    .find(|&j| wrap_angle(psi[j] - (std::f64::consts::PI - psi[i])).abs() < 1e-9)
                    .expect("mirror-symmetric hips")
            });
            std::array::from_fn(|k| (m[k] + NUM_LIMBS - m[0]) % NUM_LIMBS)
        });
        Ok(Encoder { mirror })
    }

    /// Whether the mirror fold is applied.
    pub fn folds_mirror(&self) -> bool {
        self.mirror.is_some()
    }

    /// The canonical features of `t`.
    pub fn encode(&self, t: &Transition) -> Features {
        let f = t.free_limb;
        let origin = t.holds[f];
        let mut out = [0.0; FEATURE_DIM];
        for k in 1..NUM_LIMBS {
            let h = t.holds[(k + f) % NUM_LIMBS];
            out[3 * (k - 1)] = h[0] - origin[0];
            out[3 * (k - 1) + 1] = h[1] - origin[1];
            out[3 * (k - 1) + 2] = wrap_angle(h[2] - FRAC_PI_2);
        }
        match self.mirror {
            Some(perm) => {
                let m = mirror_features(&out, &perm);
                let s = out[0] + out[3] + out[6];
                if s < 0.0 || (s == 0.0 && lex_less(&m, &out)) { m } else { out }
            }
            None => out,
        }
    }

    /// A transition whose encoding is `f`: free limb 0 at the origin with its ledge facing up.
    pub fn decode(&self, f: &Features) -> Transition {
        let mut holds = [[0.0, 0.0, FRAC_PI_2]; NUM_LIMBS];
        for k in 1..NUM_LIMBS {
            holds[k] = [f[3 * (k - 1)], f[3 * (k - 1) + 1], wrap_angle(f[3 * (k - 1) + 2] + FRAC_PI_2)];
        }
        Transition { holds, free_limb: 0 }
    }

    /// Whether `f` is canonical (its own encoding).
    pub fn is_canonical(&self, f: &Features) -> bool {
        let e = self.encode(&self.decode(f));
        e.iter().zip(f).all(|(a, b)| (a - b).abs() < 1e-12)
    }
}

/// The mirror twin of relabelled features: limb `k`'s hold becomes limb `perm[k]`'s, with `x` and the normal
/// feature negated.
fn mirror_features(f: &Features, perm: &[usize; NUM_LIMBS]) -> Features {
    let mut m = [0.0; FEATURE_DIM];
    for k in 1..NUM_LIMBS {
        let j = perm[k];
        m[3 * (j - 1)] = -f[3 * (k - 1)];
        m[3 * (j - 1) + 1] = f[3 * (k - 1) + 1];
        m[3 * (j - 1) + 2] = -f[3 * (k - 1) + 2];
    }
    // A normal feature of exactly pi maps to -pi; keep the wrapped representative.
    for k in 0..3 {
        m[3 * k + 2] = wrap_angle(m[3 * k + 2]);
    }
    m
}

fn lex_less(a: &Features, b: &Features) -> bool {
    a.iter().zip(b).find(|(x, y)| x != y).is_some_and(|(x, y)| x < y)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lemur_mirror_permutation_swaps_limbs_1_and_3() {
        let e = Encoder::new(&Robot::lemur2b()).unwrap();
        assert_eq!(e.mirror, Some([0, 3, 2, 1]));
    }

    #[test]
    fn uneven_hips_are_rejected() {
        let mut spec = Robot::lemur2b().spec().clone();
        spec.hip_angles_deg = [30.0, 135.0, 225.0, 315.0];
        let r = Robot::from_spec(spec).unwrap();
        assert!(matches!(Encoder::new(&r), Err(EncodingError::NotCyclic(_))));
    }
}
