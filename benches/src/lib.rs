//! Shared fixtures for clamber's criterion benchmarks (`just bench`).

use clamber_model::{Config, HoldId, HoldSpec, LimbSet, Robot, Terrain, TerrainSpec};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A configuration with a hold under every hand: random joints within limits, normals spread around up.
pub struct Instance {
    /// LEMUR IIb.
    pub robot: Robot,
    /// Holds 0..3 under the hands.
    pub terrain: Terrain,
    /// The configuration.
    pub q: Config,
    /// A random 3- or 4-limb support set.
    pub support: LimbSet,
}

/// `n` random instances from `seed`.
pub fn instances(seed: u64, n: usize) -> Vec<Instance> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n).map(|_| instance(&mut rng)).collect()
}

fn instance(rng: &mut ChaCha8Rng) -> Instance {
    let robot = Robot::lemur2b();
    let [hlo, hhi] = robot.hip_limits();
    let [elo, ehi] = robot.elbow_limits();
    let mut joints = [[0.0; 2]; 4];
    for j in &mut joints {
        *j = [rng.random_range(hlo..hhi), rng.random_range(elo..ehi)];
    }
    let q = Config::new(0.0, 0.0, rng.random_range(-3.2..3.2), joints);
    let holds = (0..4)
        .map(|i| {
            let h = robot.hand_position(&q, i);
            HoldSpec { id: HoldId(i as u32), x: h.x, y: h.y, normal_deg: 90.0 + rng.random_range(-100.0..100.0) }
        })
        .collect();
    let terrain = Terrain::from_spec(&TerrainSpec { incline_deg: 60.0, friction: 0.5, holds }).unwrap();
    let support = if rng.random::<bool>() { LimbSet::ALL } else { LimbSet::ALL.without(rng.random_range(0..4)) };
    Instance { robot, terrain, q, support }
}

/// A symmetric, feasible 4-hold pose of LEMUR IIb on a 60-degree wall (holds facing up under the hands).
pub fn feasible_instance() -> Instance {
    let robot = Robot::lemur2b();
    let q = Config::new(0.0, 0.0, 0.0, [[0.3, -0.6], [-0.3, 0.6], [0.3, -0.6], [-0.3, 0.6]]);
    let holds = (0..4)
        .map(|i| {
            let h = robot.hand_position(&q, i);
            HoldSpec { id: HoldId(i as u32), x: h.x, y: h.y, normal_deg: 90.0 }
        })
        .collect();
    let terrain = Terrain::from_spec(&TerrainSpec { incline_deg: 60.0, friction: 0.5, holds }).unwrap();
    Instance { robot, terrain, q, support: LimbSet::ALL }
}
