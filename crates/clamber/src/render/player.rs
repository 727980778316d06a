//! The HTML player: one self-contained page that plays a plan (`clamber render --html`).
//!
//! The page needs no network and no server (it works from `file://`). Everything it draws is computed here,
//! with the same kinematics and statics the planner uses: the robot's points at every waypoint, the centre of
//! mass, and for every motion its stance, free limb and support strip (the centre-of-mass abscissae at which
//! its holds can carry the robot without torque limits, docs/model.md section 4). The page's script only draws
//! these numbers. It has play/pause, a scrubber, a speed choice, and per-motion statistics.
//!
//! The page reports its state in `#status` (the frame shown, the number of script errors), and it accepts
//! `#frame=N` in its address to open at frame `N` through the scrubber's own input handler, so that a headless
//! browser can step it (`tests/browser/viewer.sh`).

use crate::model::{Config, Problem};
use crate::search::Motion;
use crate::statics::Statics;
use serde::Serialize;

#[derive(Serialize)]
struct Hold {
    id: u32,
    x: f64,
    y: f64,
    /// Normal angle (rad).
    n: f64,
}

#[derive(Serialize)]
struct MotionInfo {
    /// Stance as text, e.g. `[-, 1, 2, 3]`.
    stance: String,
    /// The free limb of a 3-hold stance.
    free: Option<usize>,
    /// Index of the motion's first frame.
    first: usize,
    /// Frames (waypoints) in the motion.
    frames: usize,
    /// Distance the chassis travels (m).
    chassis_path_m: f64,
    /// Largest rotation of the chassis over the motion (deg).
    rotation_deg: f64,
    /// Support strip `[lo, hi]` of the stance's holds (m); `null` for an unbounded side.
    strip: [Option<f64>; 2],
}

#[derive(Serialize)]
struct Frame {
    /// Chassis centre.
    c: [f64; 2],
    /// Per limb: hip, elbow, hand (x, y each).
    l: [[f64; 6]; 4],
    /// Centre of mass.
    m: [f64; 2],
    /// Motion index (`-1` for the start pose of a plan without motions).
    k: i64,
}

#[derive(Serialize)]
struct Page<'a> {
    title: &'a str,
    incline_deg: f64,
    friction: f64,
    goal: u32,
    chassis_radius: f64,
    link_radius: f64,
    holds: Vec<Hold>,
    motions: Vec<MotionInfo>,
    frames: Vec<Frame>,
    stats: serde_json::Value,
    /// A wall without a route: the holds the start reaches, the highest, the gap (from, to) and the span.
    no_route: Option<NoRouteInfo>,
}

#[derive(Serialize)]
struct NoRouteInfo {
    reached: Vec<u32>,
    highest: u32,
    gap: Option<[f64; 2]>,
    span: f64,
}

fn round(v: f64) -> f64 {
    (v * 1e5).round() / 1e5
}

fn frame(problem: &Problem, q: &Config, k: i64) -> Frame {
    let robot = &problem.robot;
    let pose = robot.forward(q);
    let com = robot.center_of_mass(&pose);
    let p = |v: crate::model::Vector2<f64>| [round(v.x), round(v.y)];
    Frame {
        c: p(pose.chassis),
        l: pose.limbs.map(|l| {
            let (a, b, c) = (p(l.hip), p(l.elbow), p(l.hand));
            [a[0], a[1], b[0], b[1], c[0], c[1]]
        }),
        m: p(com),
        k,
    }
}

/// The page for `problem` and its `motions` (empty for a bare problem: the start pose only).
pub(crate) fn page(
    problem: &Problem,
    motions: &[Motion],
    title: &str,
    stats: serde_json::Value,
    no_route: Option<&crate::search::NoRoute>,
) -> String {
    let statics = Statics::new(problem.robot.clone(), problem.terrain.clone());
    let mut frames = Vec::new();
    let mut infos = Vec::new();
    for (k, m) in motions.iter().enumerate() {
        let first = frames.len();
        frames.extend(m.waypoints.iter().map(|q| frame(problem, q, k as i64)));
        let strip = statics.checker(m.stance, m.stance.limbs()).map(|c| c.strip()).ok();
        let bound = |v: f64| v.is_finite().then_some(round(v));
        let path: f64 = m.waypoints.windows(2).map(|w| (w[1].x() - w[0].x()).hypot(w[1].y() - w[0].y())).sum();
        let thetas = m.waypoints.iter().map(|q| q.theta());
        let (lo, hi) = thetas.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), t| (a.min(t), b.max(t)));
        infos.push(MotionInfo {
            stance: m.stance.to_string(),
            free: m.stance.free_limb(),
            first,
            frames: m.waypoints.len(),
            chassis_path_m: round(path),
            rotation_deg: if hi >= lo { round((hi - lo).to_degrees()) } else { 0.0 },
            strip: match strip {
                Some(s) if s.lo <= s.hi => [bound(s.lo), bound(s.hi)],
                _ => [None, None],
            },
        });
    }
    if frames.is_empty()
        && let Some(q) = problem.start_config
    {
        frames.push(frame(problem, &q, -1));
    }
    let holds = problem
        .terrain
        .holds()
        .iter()
        .map(|h| Hold { id: h.id.0, x: round(h.pos.x), y: round(h.pos.y), n: round(h.normal_angle) })
        .collect();
    let data = Page {
        title,
        incline_deg: problem.terrain.incline().to_degrees(),
        friction: problem.terrain.friction(),
        goal: problem.goal_hold.0,
        chassis_radius: problem.robot.chassis_radius(),
        link_radius: problem.robot.link_radius(),
        holds,
        motions: infos,
        frames,
        stats,
        no_route: no_route.map(|n| NoRouteInfo {
            reached: n.reached.iter().map(|h| h.0).collect(),
            highest: n.highest.0,
            gap: n.gap.map(|(lo, hi)| [round(lo), round(hi)]),
            span: n.span,
        }),
    };
    // `</` cannot end the script element early once escaped.
    let json = serde_json::to_string(&data).unwrap_or_else(|_| "null".into()).replace("</", "<\\/");
    TEMPLATE.replace("__TITLE__", &html_escape(title)).replace("__DATA__", &json)
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

const TEMPLATE: &str = include_str!("player.html");
