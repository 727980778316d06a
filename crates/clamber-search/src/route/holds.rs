//! The route over the holds: each hold's distance to the goal along a graph whose edges join holds at most one
//! reach apart, which Route-MSP's relay measures progress by.

use crate::maps::HashMap;
use clamber_model::{HoldId, NUM_LIMBS, Stance, Terrain, Vector2};
use clamber_prm::{Exhausted, Termination};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Each hold's distance to `goal` along the hold graph (edges between holds at most `reach` apart), over the
/// holds in `region`; holds the graph does not connect to the goal are absent. On a dense wall this is the
/// run's largest single piece of work (a hold of a wall of 28,000 holds per m^2 has 14,000 neighbours), so it
/// asks `stop` before each hold it settles and ends with the reason when it must.
pub(crate) fn route_distances(
    terrain: &Terrain,
    goal: HoldId,
    reach: f64,
    region: (Vector2<f64>, Vector2<f64>),
    stop: &Termination,
) -> Result<HashMap<HoldId, f64>, Exhausted> {
    let mut dist: HashMap<HoldId, f64> = HashMap::default();
    if terrain.hold(goal).is_none() {
        return Ok(dist);
    }
    let inside = |p: Vector2<f64>| p.x >= region.0.x && p.y >= region.0.y && p.x <= region.1.x && p.y <= region.1.y;
    let mut heap = BinaryHeap::new();
    dist.insert(goal, 0.0);
    heap.push(Reverse((0u64, goal)));
    while let Some(Reverse((bits, h))) = heap.pop() {
        let d = f64::from_bits(bits);
        if dist.get(&h).is_some_and(|&e| e < d) {
            continue;
        }
        if let Some(why) = stop.reason() {
            return Err(why);
        }
        let p = terrain.hold(h).expect("a hold of the terrain").pos;
        let r = Vector2::repeat(reach);
        for n in terrain.holds_in_box(p - r, p + r) {
            if n.id == h || !inside(n.pos) {
                continue;
            }
            let step = (n.pos - p).norm();
            if step > reach {
                continue;
            }
            let nd = d + step;
            if dist.get(&n.id).is_none_or(|&e| nd < e) {
                dist.insert(n.id, nd);
                heap.push(Reverse((nd.to_bits(), n.id)));
            }
        }
    }
    Ok(dist)
}

/// How far along the route a stance's lead hand is: its nearest hold's route distance to the goal.
pub(crate) fn lead_distance(stance: &Stance, dist: &HashMap<HoldId, f64>) -> f64 {
    (0..NUM_LIMBS).filter_map(|i| stance.hold(i)).filter_map(|h| dist.get(&h)).copied().fold(f64::INFINITY, f64::min)
}
