//! Random equilibrium instances shared by the statics tests.
#![allow(dead_code)]

use clamber_model::{Config, HoldId, HoldSpec, LimbSet, Robot, Terrain, TerrainSpec};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A random configuration with a hold under every hand, and a random support set of 3 or 4 limbs.
pub struct Instance {
    pub robot: Robot,
    pub terrain: Terrain,
    pub q: Config,
    pub support: LimbSet,
}

pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// Joint angles uniform within limits, normals spread around "up", friction and incline varied, so that
/// both verdicts are common and many instances lie near the boundary.
pub fn random_instance(rng: &mut ChaCha8Rng) -> Instance {
    let robot = Robot::lemur2b();
    let [hlo, hhi] = robot.hip_limits();
    let [elo, ehi] = robot.elbow_limits();
    let theta = rng.random_range(-3.2..3.2);
    let mut joints = [[0.0; 2]; 4];
    for j in &mut joints {
        *j = [rng.random_range(hlo..hhi), rng.random_range(elo..ehi)];
    }
    let q = Config::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), theta, joints);
    let holds = (0..4)
        .map(|i| {
            let h = robot.hand_position(&q, i);
            HoldSpec { id: HoldId(i as u32), x: h.x, y: h.y, normal_deg: 90.0 + rng.random_range(-100.0..100.0) }
        })
        .collect();
    let incline_deg = [90.0, 60.0, 30.0][rng.random_range(0..3)];
    let friction = rng.random_range(0.1..1.0);
    let terrain = Terrain::from_spec(&TerrainSpec { incline_deg, friction, holds }).unwrap();
    let support = if rng.random::<bool>() { LimbSet::ALL } else { LimbSet::ALL.without(rng.random_range(0..4)) };
    Instance { robot, terrain, q, support }
}
