//! The static picture of a plan: terrain, the robot at the start and at every 4-hold stance (numbered), the
//! final pose, and an arrow per grasp.

use super::draw::{PANEL, View, line_px, panel, robot_group, terrain_group, text};
use crate::model::{Config, Problem};
use crate::search::Motion;
use std::fmt::Write as _;
use svg::Document;
use svg::node::element::{Rectangle, Text};

/// The static picture: terrain, the robot at the start and at every 4-hold stance (numbered), the final pose,
/// and an arrow per grasp from the released hold to the new one, labelled with its motion and limb.
pub(crate) fn static_picture(
    problem: &Problem,
    motions: &[Motion],
    v: &View,
    background: Rectangle,
    caption: Text,
) -> Document {
    let (w, h) = v.size();
    let mut doc = Document::new()
        .set("viewBox", (0, 0, w + PANEL, h))
        .set("width", w + PANEL)
        .set("height", h)
        .add(background)
        .add(terrain_group(problem, v));
    // The chassis path, faint, for orientation.
    let mut path = String::new();
    for q in motions.iter().flat_map(|m| &m.waypoints) {
        let _ = write!(path, "{:.1},{:.1} ", v.x(q.x()), v.y(q.y()));
    }
    if !path.is_empty() {
        doc = doc.add(
            svg::node::element::Polyline::new()
                .set("points", path)
                .set("fill", "none")
                .set("stroke", "#1f77b4")
                .set("stroke-opacity", 0.3)
                .set("stroke-width", 1.5),
        );
    }
    // Poses: the start, then the configuration after every grasp (the end of every 3-hold motion).
    let mut poses: Vec<(String, Config)> = problem.start_config.map(|q| ("start".to_string(), q)).into_iter().collect();
    if poses.is_empty()
        && let Some(q) = motions.first().and_then(|m| m.waypoints.first())
    {
        poses.push(("start".into(), *q));
    }
    let mut stance_no = 0;
    for m in motions.iter().filter(|m| m.stance.num_holds() == 3) {
        if let Some(q) = m.waypoints.last() {
            stance_no += 1;
            poses.push((stance_no.to_string(), *q));
        }
    }
    let n = poses.len();
    for (i, (label, q)) in poses.iter().enumerate() {
        let (colour, opacity, light) = match (i, i + 1 == n) {
            (0, _) => ("#555555", 0.85, false),
            (_, true) => ("#1f77b4", 0.9, false),
            _ => ("#5f7f9f", 0.55, true),
        };
        doc = doc.add(robot_group(&problem.robot, q, v, colour, opacity, light));
        let c = problem.robot.forward(q).chassis;
        doc = doc.add(
            text(label.clone(), v.x(c.x) - 4.0 * label.len() as f64, v.y(c.y) + 5.0, 13.0, "#10324f")
                .set("font-weight", "bold"),
        );
    }
    // Grasps: in a 3-hold motion the free limb moves from the hold it released to the one it grasps next.
    for (k, m) in motions.iter().enumerate() {
        let Some(limb) = m.stance.free_limb() else { continue };
        let from = k.checked_sub(1).and_then(|j| motions[j].stance.hold(limb));
        let to = motions.get(k + 1).map(|n| n.stance).and_then(|s| s.hold(limb));
        let hold_pos = |id: Option<crate::model::HoldId>| id.and_then(|id| problem.terrain.hold(id)).map(|h| h.pos);
        let (Some(a), Some(b)) =
            (hold_pos(from), hold_pos(to.or_else(|| (k + 1 == motions.len()).then_some(problem.goal_hold))))
        else {
            continue;
        };
        let (ax, ay, bx, by) = (v.x(a.x), v.y(a.y), v.x(b.x), v.y(b.y));
        let len = (bx - ax).hypot(by - ay).max(1e-9);
        let (ux, uy) = ((bx - ax) / len, (by - ay) / len);
        // Stop short of the hold, and draw the head.
        let (ex, ey) = (bx - 8.0 * ux, by - 8.0 * uy);
        doc = doc
            .add(line_px(ax, ay, ex, ey, "#ff7f0e", 2.0).set("stroke-opacity", 0.85))
            .add(line_px(ex, ey, ex - 7.0 * ux + 4.0 * uy, ey - 7.0 * uy - 4.0 * ux, "#ff7f0e", 2.0))
            .add(line_px(ex, ey, ex - 7.0 * ux - 4.0 * uy, ey - 7.0 * uy + 4.0 * ux, "#ff7f0e", 2.0))
            // Labels of grasps along the same line would coincide: stagger them along it.
            .add(text(
                format!("{k}: limb {limb}"),
                ax + (0.35 + 0.1 * (k % 4) as f64) * (bx - ax) + 6.0,
                ay + (0.35 + 0.1 * (k % 4) as f64) * (by - ay),
                10.0,
                "#b35900",
            ));
    }
    doc.add(caption).add(panel(problem, w, h, motions.len()))
}

/// The no-route diagnosis over a picture: the holds the start reaches ringed in green, the band above them up
/// to the next hold as a red band across the wall, and a line saying so.
pub(crate) fn no_route_overlay(
    mut doc: Document,
    problem: &Problem,
    no_route: &crate::search::NoRoute,
    v: &View,
) -> Document {
    let (w, _) = v.size();
    if let Some((lo, hi)) = no_route.gap {
        let (top, bottom) = (v.y(hi), v.y(lo));
        doc = doc
            .add(
                Rectangle::new()
                    .set("x", 0)
                    .set("y", top)
                    .set("width", w)
                    .set("height", (bottom - top).max(1.0))
                    .set("fill", "#d62728")
                    .set("fill-opacity", 0.15),
            )
            .add(text(
                format!("no route: no hold above {lo:.2} m can be grasped (the next is at {hi:.2} m)"),
                10.0,
                (top + bottom) / 2.0 + 5.0,
                13.0,
                "#a01c1c",
            ));
    }
    for h in no_route.reached.iter().filter_map(|&id| problem.terrain.hold(id)) {
        let ring = svg::node::element::Circle::new()
            .set("cx", v.x(h.pos.x))
            .set("cy", v.y(h.pos.y))
            .set("r", 7)
            .set("fill", "none")
            .set("stroke", "#2ca02c")
            .set("stroke-width", if h.id == no_route.highest { 3.0 } else { 1.5 });
        doc = doc.add(ring);
    }
    doc
}
