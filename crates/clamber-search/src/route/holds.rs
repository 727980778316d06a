//! The route over the holds: each hold's distance to the goal along a graph of the holds, which Route-MSP's
//! relay measures progress by.
//!
//! The graph ([`RouteSteps`]) has two kinds of edges:
//!
//! - **limb steps**, between holds at most one limb's reach (`L1 + L2`) apart, which cost their length: the
//!   moves a climber makes on a wall where holds are many;
//! - **stance steps**, between holds further apart but at most a stance's span apart (the largest distance two
//!   hands of one stance can be apart, `transition::hand_distance_bound`), which cost
//!   [`STANCE_STEP_FACTOR`] times their length: the robot can bridge them, but only by spreading its limbs.
//!
//! Stance steps are added only when limb steps leave a hold of the region unconnected to the goal, so on the
//! walls where holds are many (every wall with a route, docs/results.md) the route is what it always was. Before
//! they existed, a start hold or a goal with no neighbour within a limb's reach left the relay unable to measure
//! any advance, and Route-MSP gave up on climbable sparse walls after a few seconds (issue 28).

use crate::maps::HashMap;
use crate::transition::hand_distance_bound;
use clamber_model::{HoldId, NUM_LIMBS, Robot, Stance, Terrain, Vector2};
use clamber_prm::{Exhausted, Termination};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// What a stance step costs per metre, relative to a limb step's 1: bridging a gap is possible but takes the
/// robot's whole span, so a route prefers to go round it where holds allow.
pub const STANCE_STEP_FACTOR: f64 = 2.0;

/// The two edge lengths of the route graph (m); see the [module documentation](self).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RouteSteps {
    /// Limb steps: at most this long, at cost 1 per metre.
    pub limb: f64,
    /// Stance steps: at most this long, at cost [`STANCE_STEP_FACTOR`] per metre.
    pub stance: f64,
}

impl RouteSteps {
    /// The steps of `robot`: one limb's reach, and the largest hand distance of one stance.
    pub fn of(robot: &Robot) -> RouteSteps {
        let span = (0..NUM_LIMBS)
            .flat_map(|a| (0..NUM_LIMBS).map(move |b| (a, b)))
            .filter(|(a, b)| a != b)
            .map(|(a, b)| hand_distance_bound(robot, a, b))
            .fold(0.0, f64::max);
        RouteSteps { limb: robot.max_reach(), stance: span.max(robot.max_reach()) }
    }

    /// Limb steps only (the route before stance steps existed).
    pub fn limb_only(limb: f64) -> RouteSteps {
        RouteSteps { limb, stance: limb }
    }
}

/// Each hold's distance to `goal` along the route graph of `steps`, over the holds in `region`, with
/// `penalty[h]` (m) added to every edge into hold `h` (where the relay met dead ends: Route-MSP's later rounds);
/// holds the graph does not connect to the goal are absent. Stance steps are used only when limb steps leave a hold of the
/// region unconnected. On a dense wall this is the run's largest single piece of work (a hold of a wall of
/// 28,000 holds per m^2 has 14,000 neighbours), so it asks `stop` before each hold it settles and ends with the
/// reason when it must.
pub(crate) fn route_distances(
    terrain: &Terrain,
    goal: HoldId,
    steps: RouteSteps,
    region: (Vector2<f64>, Vector2<f64>),
    penalty: &HashMap<HoldId, f64>,
    stop: &Termination,
) -> Result<HashMap<HoldId, f64>, Exhausted> {
    let limb = distances(terrain, goal, RouteSteps::limb_only(steps.limb), region, penalty, stop)?;
    if steps.stance <= steps.limb {
        return Ok(limb);
    }
    if limb.len() >= terrain.holds_in_box(region.0, region.1).len() {
        return Ok(limb);
    }
    distances(terrain, goal, steps, region, penalty, stop)
}

/// Dijkstra from `goal` over the route graph of `steps` within `region`.
fn distances(
    terrain: &Terrain,
    goal: HoldId,
    steps: RouteSteps,
    region: (Vector2<f64>, Vector2<f64>),
    penalty: &HashMap<HoldId, f64>,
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
    let longest = steps.limb.max(steps.stance);
    while let Some(Reverse((bits, h))) = heap.pop() {
        let d = f64::from_bits(bits);
        if dist.get(&h).is_some_and(|&e| e < d) {
            continue;
        }
        if let Some(why) = stop.reason() {
            return Err(why);
        }
        let p = terrain.hold(h).expect("a hold of the terrain").pos;
        let r = Vector2::repeat(longest);
        for n in terrain.holds_in_box(p - r, p + r) {
            if n.id == h || !inside(n.pos) {
                continue;
            }
            let length = (n.pos - p).norm();
            let step = if length <= steps.limb {
                length
            } else if length <= steps.stance {
                STANCE_STEP_FACTOR * length
            } else {
                continue;
            };
            let nd = d + step + penalty.get(&n.id).copied().unwrap_or(0.0);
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
