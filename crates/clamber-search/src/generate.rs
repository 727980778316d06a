//! Random terrains and problems, and exhaustive step counts.

use crate::transition::{NodeKey, successors};
use clamber_model::{
    Branch, Config, HoldId, HoldSpec, NUM_LIMBS, Problem, Robot, Stance, Terrain, TerrainSpec, Vector2,
};
use clamber_prm::{Budget, Exhausted, SampleOutcome, StanceSampler, Termination};
use clamber_statics::Statics;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::collections::{HashMap, HashSet, VecDeque};

/// Parameters of [`random_problem`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TerrainParams {
    /// Total number of holds (including the four of the start stance).
    pub holds: usize,
    /// Width of the region of extra holds (m), centred on the start.
    pub width: f64,
    /// Height of the region of extra holds above the start's lower holds (m).
    pub height: f64,
    /// Smallest distance between two holds (m).
    pub min_spacing: f64,
    /// Normals are `90 +- normal_spread_deg` (uniform).
    pub normal_spread_deg: f64,
    /// Wall incline (degrees).
    pub incline_deg: f64,
    /// Friction.
    pub friction: f64,
    /// `Some(rung)`: instead of uniform placement, a ladder: extra holds alternate left and right of the
    /// centre line (at `+- width / 2`), `rung` metres apart in height, with small random jitter. Long plans
    /// with few holds come from ladders.
    pub ladder_rung: Option<f64>,
}

impl Default for TerrainParams {
    fn default() -> Self {
        TerrainParams {
            holds: 20,
            width: 1.2,
            height: 1.2,
            min_spacing: 0.15,
            normal_spread_deg: 45.0,
            incline_deg: 60.0,
            friction: 0.5,
            ladder_rung: None,
        }
    }
}

/// The compact start pose clamber's generated problems use: hands at `(+-0.3, +-0.3)` from the chassis
/// centre, elbows bent outwards.
pub fn start_pose(robot: &Robot) -> Option<Config> {
    let mut q = Config::new(0.0, 0.0, 0.0, [[0.0; 2]; NUM_LIMBS]);
    for i in 0..NUM_LIMBS {
        let psi = robot.hip_angles()[i];
        let target = Vector2::new(0.3 * psi.cos().signum(), 0.3 * psi.sin().signum());
        let branch = if i % 2 == 0 { Branch::Negative } else { Branch::Positive };
        let (a, b) = robot.limb_ik(0.0, 0.0, 0.0, i, target, branch).ok()?;
        q.set_limb(i, a, b);
    }
    Some(q)
}

/// Holds 0..3 exactly under the hands of the start pose `q`, ledges facing up.
fn start_holds(robot: &Robot, q: &Config) -> Vec<HoldSpec> {
    (0..NUM_LIMBS)
        .map(|i| {
            let h = robot.hand_position(q, i);
            HoldSpec { id: HoldId(i as u32), x: h.x, y: h.y, normal_deg: 90.0 }
        })
        .collect()
}

/// The problem on `terrain` from the start pose `q` on holds 0..3 to `goal`, if that start is feasible.
fn finish(robot: &Robot, q: Config, terrain: TerrainSpec, goal: HoldId, name: &str) -> Option<Problem> {
    let terrain = Terrain::from_spec(&terrain).ok()?;
    let start = Stance::new([Some(0), Some(1), Some(2), Some(3)]);
    Statics::new(robot.clone(), terrain.clone()).check(&q, start).ok()?.ok()?;
    Some(Problem {
        name: name.into(),
        robot: robot.clone(),
        terrain,
        start_stance: start,
        start_config: Some(q),
        goal_hold: goal,
    })
}

/// A random terrain with the start stance on holds 0..3 under the start pose's hands (ledges facing up), extra
/// holds uniform in the region above it with a minimum spacing, and goal hold `holds - 1` (to be replaced
/// by [`choose_goal`]).
pub fn random_problem(robot: &Robot, p: &TerrainParams, seed: u64, name: &str) -> Option<Problem> {
    let q = start_pose(robot)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut holds = start_holds(robot, &q);
    if let Some(rung) = p.ladder_rung {
        let top = holds.iter().map(|h| h.y).fold(f64::NEG_INFINITY, f64::max);
        for k in 0..p.holds - NUM_LIMBS {
            let side = if k % 2 == 0 { -1.0 } else { 1.0 };
            let x = side * p.width / 2.0 + rng.random_range(-0.03..0.03);
            let y = top + rung * (k + 1) as f64 + rng.random_range(-0.02..0.02);
            let n = 90.0 + rng.random_range(-p.normal_spread_deg..=p.normal_spread_deg);
            holds.push(HoldSpec { id: HoldId(holds.len() as u32), x, y, normal_deg: n });
        }
    }
    let mut tries = 0;
    while holds.len() < p.holds && tries < 100_000 {
        tries += 1;
        let (x, y) = (rng.random_range(-p.width / 2.0..p.width / 2.0), rng.random_range(-0.3..p.height));
        if holds.iter().all(|h| (h.x - x).hypot(h.y - y) >= p.min_spacing) {
            let n = 90.0 + rng.random_range(-p.normal_spread_deg..=p.normal_spread_deg);
            holds.push(HoldSpec { id: HoldId(holds.len() as u32), x, y, normal_deg: n });
        }
    }
    if holds.len() < p.holds {
        return None;
    }
    let terrain = TerrainSpec { incline_deg: p.incline_deg, friction: p.friction, holds };
    finish(robot, q, terrain, HoldId(p.holds as u32 - 1), name)
}

/// Parameters of [`wall_problem`]: a tall wall at a given hold density, its goal at the top, without a
/// prescribed step count.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WallParams {
    /// Width of the wall (m), centred on the start.
    pub width: f64,
    /// Height of the wall above the start's upper holds (m).
    pub height: f64,
    /// Random holds per square metre (the paper's problems have about 20).
    pub density: f64,
    /// Smallest distance between two random holds (m).
    pub min_spacing: f64,
    /// Normals of random holds are `90 +- normal_spread_deg` (uniform).
    pub normal_spread_deg: f64,
    /// Wall incline (degrees).
    pub incline_deg: f64,
    /// Friction.
    pub friction: f64,
    /// `Some(rung)`: a guaranteed route as well, two columns of up-facing holds at `x = +-0.3` m every `rung`
    /// metres up to the top.
    pub route_rung: Option<f64>,
    /// `Some((from, to))`: no hold at a height `y` in `(from, to)` (m): a band of the wall without holds, as a
    /// test of the planners' "no route" diagnosis.
    #[serde(default)]
    pub gap: Option<(f64, f64)>,
}

impl Default for WallParams {
    fn default() -> Self {
        WallParams {
            width: 1.2,
            height: 3.0,
            density: 20.0,
            min_spacing: 0.1,
            normal_spread_deg: 45.0,
            incline_deg: 60.0,
            friction: 0.5,
            route_rung: None,
            gap: None,
        }
    }
}

/// A tall wall: the start stance on holds 0..3 under the start pose's hands, the guaranteed route if asked
/// for, then random holds at `density` per square metre over the wall (`[-width/2, width/2] x [-0.3,
/// height]`), at least `min_spacing` apart. The goal is the highest hold. `None` when the start is not
/// feasible or the parameters leave no room.
pub fn wall_problem(robot: &Robot, p: &WallParams, seed: u64, name: &str) -> Option<Problem> {
    let q = start_pose(robot)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut holds = start_holds(robot, &q);
    let top_start = holds.iter().map(|h| h.y).fold(f64::NEG_INFINITY, f64::max);
    let in_gap = |y: f64| p.gap.is_some_and(|(from, to)| y > from && y < to);
    if let Some(rung) = p.route_rung.filter(|r| *r > 0.0) {
        let mut y = top_start + rung;
        while y <= top_start + p.height + 1e-9 {
            for x in [-0.3, 0.3] {
                if !in_gap(y) {
                    holds.push(HoldSpec { id: HoldId(holds.len() as u32), x, y, normal_deg: 90.0 });
                }
            }
            y += rung;
        }
    }
    let (y0, y1) = (-0.3, top_start + p.height);
    let target = holds.len() + (p.density * p.width * (y1 - y0)).round() as usize;
    let mut tries = 0usize;
    while holds.len() < target && tries < 200 * target {
        tries += 1;
        let (x, y) = (rng.random_range(-p.width / 2.0..p.width / 2.0), rng.random_range(y0..y1));
        if !in_gap(y) && holds.iter().all(|h| (h.x - x).hypot(h.y - y) >= p.min_spacing) {
            let n = 90.0 + rng.random_range(-p.normal_spread_deg..=p.normal_spread_deg);
            holds.push(HoldSpec { id: HoldId(holds.len() as u32), x, y, normal_deg: n });
        }
    }
    let goal = holds.iter().skip(NUM_LIMBS).max_by(|a, b| a.y.total_cmp(&b.y))?.id;
    let terrain = TerrainSpec { incline_deg: p.incline_deg, friction: p.friction, holds };
    finish(robot, q, terrain, goal, name)
}

/// Fewest one-step motions after which each hold can be grasped, by exhaustive breadth-first search over
/// transitions: every transition met is sampled with `budget` samples (one-step connectivity is assumed, as
/// in Basic-MSP's first stage), up to `max_steps` motions or `max_transitions` sampled transitions.
pub fn min_steps(
    problem: &Problem,
    budget: u64,
    max_steps: u32,
    max_transitions: usize,
    seed: u64,
) -> HashMap<HoldId, u32> {
    min_steps_until(problem, budget, max_steps, max_transitions, seed, None).0
}

/// Whether the start stance of `problem` has a feasible configuration: its given one (which loading
/// checked), else one found by sampling the stance with `budget` samples (drawn from a generator of its own,
/// seeded from `seed`), until `stop` says otherwise. `Some(false)` proves nothing either: sampling cannot show a
/// stance empty. `None`: `stop` ended the sampling first.
pub fn start_feasible(problem: &Problem, budget: u64, seed: u64, stop: &Termination) -> Option<bool> {
    if problem.start_config.is_some() {
        return Some(true);
    }
    let statics = Statics::new(problem.robot.clone(), problem.terrain.clone());
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5747_4152_5453);
    let Ok(checker) = statics.checker(problem.start_stance, problem.start_stance.limbs()) else { return Some(false) };
    match StanceSampler::new(checker).sample_until(&mut rng, &Budget::count(budget), stop) {
        SampleOutcome::Found { .. } => Some(true),
        SampleOutcome::NotFound { reason: Exhausted::Count, .. } => Some(false),
        SampleOutcome::NotFound { .. } => None,
    }
}

/// [`min_steps`] that stops at `deadline`: returns the step counts found so far and whether the search
/// finished (`false` when the deadline ended it, so a hold's absence then proves nothing). The deadline is
/// asked before every transition is sampled, so a wall of a million holds, whose stances have tens of
/// thousands of successors, stops on time too. A start stance without a feasible configuration
/// ([`start_feasible`]) reaches nothing, not even its own holds, and the search counts as unfinished.
pub fn min_steps_until(
    problem: &Problem,
    budget: u64,
    max_steps: u32,
    max_transitions: usize,
    seed: u64,
    deadline: Option<std::time::Instant>,
) -> (HashMap<HoldId, u32>, bool) {
    let stop = deadline.map_or_else(Termination::never, Termination::at);
    if start_feasible(problem, budget, seed, &stop) != Some(true) {
        return (HashMap::new(), false);
    }
    let statics = Statics::new(problem.robot.clone(), problem.terrain.clone());
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut feasible: HashMap<(Stance, usize), bool> = HashMap::new();
    let late = || stop.reason().is_some();
    // A transition's sampling stops at the deadline too (a budget of billions of samples is minutes): then the
    // search is unfinished and the transition's answer is not kept.
    let mut test = |s: Stance, limb: usize, rng: &mut ChaCha8Rng| -> bool {
        if let Some(&known) = feasible.get(&(s, limb)) {
            return known;
        }
        let outcome = StanceSampler::transition(&statics, s, limb)
            .map(|mut x| x.sample_until(rng, &Budget::count(budget), &stop));
        let known = match outcome {
            Ok(SampleOutcome::Found { .. }) => true,
            Ok(SampleOutcome::NotFound { reason: Exhausted::Count, .. }) | Err(_) => false,
            Ok(SampleOutcome::NotFound { .. }) => return false,
        };
        feasible.insert((s, limb), known);
        known
    };
    let mut best: HashMap<HoldId, u32> = HashMap::new();
    // BFS over the 4-hold stances reached by grasping, as the planners' nodes: the start, then Grasp nodes
    // (the limb that just grasped), counting motions. The successor rules are the planners' own.
    let mut seen: HashSet<NodeKey> = HashSet::new();
    let mut queue = VecDeque::new();
    queue.push_back((NodeKey::Start, 0u32));
    seen.insert(NodeKey::Start);
    let mut sampled = 0;
    let mut finished = true;
    let (mut releases, mut grasps) = (Vec::new(), Vec::new());
    'search: while let Some((key, steps)) = queue.pop_front() {
        if late() {
            finished = false;
            break;
        }
        if steps + 2 > max_steps {
            continue;
        }
        releases.clear();
        successors(problem, key, &mut releases);
        for &release in &releases {
            let Some(t) = release.transition() else { continue };
            sampled += 1;
            if sampled > max_transitions {
                finished = false;
                continue;
            }
            if late() {
                finished = false;
                break 'search;
            }
            if !test(t.stance, t.free_limb, &mut rng) {
                continue;
            }
            grasps.clear();
            successors(problem, release, &mut grasps);
            for &grasp in &grasps {
                // Re-grasping the hold just released is no step.
                let Some(g) = grasp.transition().filter(|g| g.stance != t.stance) else { continue };
                if late() {
                    finished = false;
                    break 'search;
                }
                if !test(g.stance, g.free_limb, &mut rng) {
                    continue;
                }
                let h = g.stance.hold(g.free_limb).expect("a grasp");
                let e = best.entry(h).or_insert(steps + 2);
                *e = (*e).min(steps + 2);
                if seen.insert(grasp) {
                    queue.push_back((grasp, steps + 2));
                }
            }
        }
    }
    // The start stance's holds are held after 0 motions (as `plan` answers with the empty plan).
    for l in 0..NUM_LIMBS {
        if let Some(h) = problem.start_stance.hold(l) {
            best.insert(h, 0);
        }
    }
    (best, finished)
}

/// Picks as goal a hold first graspable after exactly `steps` motions (the highest such hold), if any.
pub fn choose_goal(problem: &Problem, depths: &HashMap<HoldId, u32>, steps: u32) -> Option<HoldId> {
    depths
        .iter()
        .filter(|(h, d)| **d == steps && !problem.start_stance.uses(**h))
        .max_by(|a, b| {
            let (ya, yb) = (problem.terrain.hold(*a.0).map(|h| h.pos.y), problem.terrain.hold(*b.0).map(|h| h.pos.y));
            ya.partial_cmp(&yb).unwrap_or(std::cmp::Ordering::Equal).then(b.0.cmp(a.0))
        })
        .map(|(h, _)| *h)
}

/// What [`problem_with_steps`] found for a seed whose terrain has no hold first graspable after exactly the
/// steps asked for: how many holds are first graspable after each number of motions.
pub type StepCounts = std::collections::BTreeMap<u32, usize>;

/// The first seed of `seeds` whose random terrain (`p`) has a hold first graspable after exactly `steps`
/// motions (exhaustive search, `budget` samples per transition), with its problem (that hold the goal);
/// `missed` hears of every seed that has none. `None` when no seed of the range has one.
///
/// The search has no wall-clock cap and can take minutes on terrains of many holds and a long step count:
/// [`problem_with_steps_until`] stops at a deadline.
pub fn problem_with_steps(
    robot: &Robot,
    p: &TerrainParams,
    steps: u32,
    budget: u64,
    seeds: std::ops::Range<u64>,
    name: &str,
    missed: &mut dyn FnMut(u64, &StepCounts),
) -> Option<(u64, Problem)> {
    match problem_with_steps_until(robot, p, steps, budget, seeds, name, None, missed) {
        StepsOutcome::Found { seed, problem } => Some((seed, *problem)),
        StepsOutcome::NoSeed | StepsOutcome::TimedOut { .. } => None,
    }
}

/// How [`problem_with_steps_until`] ended.
#[derive(Debug, Clone)]
pub enum StepsOutcome {
    /// `seed`'s terrain has a hold first graspable after exactly the steps asked for; `problem` has it as
    /// its goal.
    Found {
        /// The seed whose terrain it is.
        seed: u64,
        /// The problem, its goal that hold.
        problem: Box<Problem>,
    },
    /// No seed of the range has such a hold (each was searched to the end, or to the search's cap of
    /// transitions).
    NoSeed,
    /// The deadline came while `seed`'s terrain was searched; the seeds before it have no such hold, and
    /// nothing is known of `seed` and the seeds after it.
    TimedOut {
        /// The seed being searched when the deadline came.
        seed: u64,
    },
}

/// [`problem_with_steps`] that stops at `deadline`, between transitions and inside a transition's
/// sampling ([`min_steps_until`]). A seed whose search the deadline cut short gives
/// [`StepsOutcome::TimedOut`] even where the holds found so far include one at `steps`: the answer is then
/// only ever a completed search's.
#[allow(clippy::too_many_arguments)]
pub fn problem_with_steps_until(
    robot: &Robot,
    p: &TerrainParams,
    steps: u32,
    budget: u64,
    seeds: std::ops::Range<u64>,
    name: &str,
    deadline: Option<std::time::Instant>,
    missed: &mut dyn FnMut(u64, &StepCounts),
) -> StepsOutcome {
    let late = || deadline.is_some_and(|d| std::time::Instant::now() >= d);
    for seed in seeds {
        if late() {
            return StepsOutcome::TimedOut { seed };
        }
        let Some(mut problem) = random_problem(robot, p, seed, name) else { continue };
        let (depths, finished) = min_steps_until(&problem, budget, steps, 200_000, seed, deadline);
        if !finished && late() {
            return StepsOutcome::TimedOut { seed };
        }
        match choose_goal(&problem, &depths, steps) {
            Some(goal) => {
                problem.goal_hold = goal;
                return StepsOutcome::Found { seed, problem: Box::new(problem) };
            }
            None => {
                let mut counts = StepCounts::new();
                for d in depths.values() {
                    *counts.entry(*d).or_insert(0) += 1;
                }
                missed(seed, &counts);
            }
        }
    }
    StepsOutcome::NoSeed
}

impl TerrainParams {
    /// Checks the parameters: the first out of its range, as `(field, rule, value)` (the command line names
    /// the field by its flag).
    pub fn check(&self) -> Result<(), (&'static str, &'static str, String)> {
        let show = clamber_model::error::show;
        let finite_in = |v: f64, lo: f64, hi: f64| v.is_finite() && v >= lo && v <= hi;
        let checks: [(bool, &str, &str, String); 6] = [
            ((5..=100_000).contains(&self.holds), "holds", "in 5..=100000", self.holds.to_string()),
            (finite_in(self.width, 1e-3, 1000.0), "width", "in [0.001, 1000] m", show(self.width)),
            (finite_in(self.height, 1e-3, 1000.0), "height", "in [0.001, 1000] m", show(self.height)),
            (finite_in(self.min_spacing, 0.0, 100.0), "min_spacing", "in [0, 100] m", show(self.min_spacing)),
            (
                finite_in(self.normal_spread_deg, 0.0, 360.0),
                "normal_spread_deg",
                "in [0, 360] degrees",
                show(self.normal_spread_deg),
            ),
            (
                self.ladder_rung.is_none_or(|r| finite_in(r, 1e-3, 100.0)),
                "ladder_rung",
                "in [0.001, 100] m",
                self.ladder_rung.map(show).unwrap_or_default(),
            ),
        ];
        first_failed(checks)
    }
}

impl WallParams {
    /// Whether every parameter is in its range ([`check`](Self::check) says which is not).
    pub fn is_valid(&self) -> bool {
        self.check().is_ok()
    }

    /// The first parameter out of its range, as (field, rule, value), or `Ok`: width in [0.5, 100] m, height
    /// in [0.1, 200] m, density in [0, 400] holds per m^2 and above 0 without a route (a wall of only the
    /// start's holds has no goal above them), spacing in [0, 10] m, normal spread in [0, 360] degrees, route
    /// rung in [0.05, 0.5] m, a gap of finite bounds, from below to.
    pub fn check(&self) -> Result<(), (&'static str, &'static str, String)> {
        let show = clamber_model::error::show;
        let finite_in = |v: f64, lo: f64, hi: f64| v.is_finite() && v >= lo && v <= hi;
        let gap = |(a, b): (f64, f64)| format!("{},{}", show(a), show(b));
        let checks: [(bool, &str, &str, String); 8] = [
            (finite_in(self.width, 0.5, 100.0), "width", "in [0.5, 100] m", show(self.width)),
            (finite_in(self.height, 0.1, 200.0), "height", "in [0.1, 200] m", show(self.height)),
            (finite_in(self.density, 0.0, 400.0), "density", "in [0, 400] holds per m^2", show(self.density)),
            (
                self.density > 0.0 || self.route_rung.is_some(),
                "density",
                "above 0 without a route (a wall of the start's holds alone has no goal)",
                show(self.density),
            ),
            (finite_in(self.min_spacing, 0.0, 10.0), "min_spacing", "in [0, 10] m", show(self.min_spacing)),
            (
                finite_in(self.normal_spread_deg, 0.0, 360.0),
                "normal_spread_deg",
                "in [0, 360] degrees",
                show(self.normal_spread_deg),
            ),
            (
                self.route_rung.is_none_or(|r| finite_in(r, 0.05, 0.5)),
                "route_rung",
                "in [0.05, 0.5] m",
                self.route_rung.map(show).unwrap_or_default(),
            ),
            (
                self.gap.is_none_or(|(a, b)| finite_in(a, -1e3, 1e3) && finite_in(b, -1e3, 1e3) && a < b),
                "gap",
                "FROM,TO with finite FROM < TO",
                self.gap.map(gap).unwrap_or_default(),
            ),
        ];
        first_failed(checks)
    }
}

/// The first of `checks` that failed, as (field, rule, value).
fn first_failed<const N: usize>(
    checks: [(bool, &'static str, &'static str, String); N],
) -> Result<(), (&'static str, &'static str, String)> {
    match checks.into_iter().find(|c| !c.0) {
        Some((_, field, rule, value)) => Err((field, rule, value)),
        None => Ok(()),
    }
}

/// A wall of the scaling suite, the recipe of `fixtures/problems/wall-*.ron`: `height` m above the start,
/// 1.2 m wide, 20 random holds per square metre at least 0.15 m apart with normals within 45 degrees of up,
/// and a guaranteed two-column route with rungs every 0.2 m; seed `seed`.
pub fn route_wall(robot: &Robot, height: f64, seed: u64) -> Option<Problem> {
    let params = WallParams { height, min_spacing: 0.15, route_rung: Some(0.2), ..Default::default() };
    wall_problem(robot, &params, seed, &format!("wall-{height}m-{seed}"))
}
