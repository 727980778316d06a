//! The animated picture of a plan: the robot moving through every waypoint (SMIL; a viewer without SMIL shows
//! the start pose).

use super::draw::{PANEL, SCALE, View, line_px, panel, terrain_group};
use crate::model::{Config, Pose, Problem};
use crate::search::Motion;
use svg::Document;
use svg::node::element::{Animate, Circle, Group, Rectangle, Text};

/// Key frames at most: a longer plan is sampled every few waypoints.
const MAX_KEYS: usize = 600;

/// The animation of `motions` over `seconds`, and its number of key frames; `None` without waypoints.
pub(crate) fn animation(
    problem: &Problem,
    motions: &[Motion],
    v: &View,
    background: Rectangle,
    caption: Text,
    seconds: f64,
) -> Option<(Document, usize)> {
    let all: Vec<Config> = motions.iter().flat_map(|m| m.waypoints.iter().copied()).collect();
    let &last = all.last()?;
    let step = all.len().div_ceil(MAX_KEYS).max(1);
    let keys: Vec<&Config> = all.iter().step_by(step).chain(std::iter::once(&last)).collect();
    let dur = format!("{seconds}s");
    let anim = |attr: &str, vals: Vec<f64>| {
        let values: Vec<String> = vals.iter().map(|x| format!("{x:.1}")).collect();
        Animate::new()
            .set("attributeName", attr)
            .set("values", values.join(";"))
            .set("dur", dur.clone())
            .set("repeatCount", "indefinite")
    };
    let poses: Vec<_> = keys.iter().map(|q| problem.robot.forward(q)).collect();
    let mut g = Group::new();
    let width = 2.0 * problem.robot.link_radius() * SCALE;
    for limb in 0..4 {
        for link in 0..2 {
            let ends = |p: &Pose| {
                let l = &p.limbs[limb];
                if link == 0 { (l.hip, l.elbow) } else { (l.elbow, l.hand) }
            };
            // Static coordinates of the first pose: a viewer without SMIL shows the start pose.
            let (p0, p1) = ends(&poses[0]);
            let mut line = line_px(v.x(p0.x), v.y(p0.y), v.x(p1.x), v.y(p1.y), "#1f77b4", width);
            line = line.add(anim("x1", poses.iter().map(|p| v.x(ends(p).0.x)).collect()));
            line = line.add(anim("y1", poses.iter().map(|p| v.y(ends(p).0.y)).collect()));
            line = line.add(anim("x2", poses.iter().map(|p| v.x(ends(p).1.x)).collect()));
            line = line.add(anim("y2", poses.iter().map(|p| v.y(ends(p).1.y)).collect()));
            g = g.add(line);
        }
    }
    let mut c = Circle::new()
        .set("cx", v.x(poses[0].chassis.x))
        .set("cy", v.y(poses[0].chassis.y))
        .set("r", problem.robot.chassis_radius() * SCALE)
        .set("fill", "#1f77b4")
        .set("fill-opacity", 0.5)
        .set("stroke", "#1f77b4");
    c = c.add(anim("cx", poses.iter().map(|p| v.x(p.chassis.x)).collect()));
    c = c.add(anim("cy", poses.iter().map(|p| v.y(p.chassis.y)).collect()));
    g = g.add(c);
    let (w, h) = v.size();
    let doc = Document::new()
        .set("viewBox", (0, 0, w + PANEL, h))
        .set("width", w + PANEL)
        .set("height", h)
        .add(background)
        .add(terrain_group(problem, v))
        .add(g)
        .add(caption)
        .add(panel(problem, w, h, motions.len()));
    Some((doc, keys.len()))
}
