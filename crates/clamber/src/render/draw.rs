//! The drawing parts every picture shares: the view and its scale, the robot, the terrain and the side panel.

use crate::model::{Config, Problem, Robot, Vector2};
use std::fmt::Write as _;
use svg::node::element::{Circle, Group, Line, Polygon, Rectangle, Text};

/// Pixels per metre.
pub(crate) const SCALE: f64 = 400.0;

/// The part of the wall drawn (m), and its mapping to pixels (y up the slope is up the page).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// The lower left corner (m).
    pub min: Vector2<f64>,
    /// The upper right corner (m).
    pub max: Vector2<f64>,
}

impl View {
    /// The pixel abscissa of `v` (m).
    pub fn x(&self, v: f64) -> f64 {
        (v - self.min.x) * SCALE
    }
    /// The pixel ordinate of `v` (m).
    pub fn y(&self, v: f64) -> f64 {
        (self.max.y - v) * SCALE
    }
    /// Width and height (px).
    pub fn size(&self) -> (f64, f64) {
        ((self.max.x - self.min.x) * SCALE, (self.max.y - self.min.y) * SCALE)
    }
}

/// The robot at `q`: links as capsules of their real width, or (`light`) as thin lines with an unfilled
/// chassis, so that many poses can overlap and stay readable.
pub(crate) fn robot_group(robot: &Robot, q: &Config, v: &View, colour: &str, opacity: f64, light: bool) -> Group {
    let pose = robot.forward(q);
    let mut g = Group::new().set("opacity", opacity);
    let w = if light { 2.0 } else { 2.0 * robot.link_radius() * SCALE };
    for l in &pose.limbs {
        for (a, b) in [(l.hip, l.elbow), (l.elbow, l.hand)] {
            g = g.add(
                Line::new()
                    .set("x1", v.x(a.x))
                    .set("y1", v.y(a.y))
                    .set("x2", v.x(b.x))
                    .set("y2", v.y(b.y))
                    .set("stroke", colour)
                    .set("stroke-width", w)
                    .set("stroke-linecap", "round"),
            );
        }
    }
    g.add(
        Circle::new()
            .set("cx", v.x(pose.chassis.x))
            .set("cy", v.y(pose.chassis.y))
            .set("r", robot.chassis_radius() * SCALE)
            .set("fill", colour)
            .set("fill-opacity", if light { 0.0 } else { 0.5 })
            .set("stroke", colour),
    )
}

pub(crate) fn terrain_group(p: &Problem, v: &View) -> Group {
    let mut g = Group::new();
    let inside = |q: &Vector2<f64>| q.x >= v.min.x && q.x <= v.max.x && q.y >= v.min.y && q.y <= v.max.y;
    for h in p.terrain.holds().iter().filter(|h| inside(&h.pos)) {
        // A ledge icon: the hold is the centre of the long edge; the ledge lies behind it, opposite the normal.
        let (n, t) = (h.normal, h.tangent);
        let pts = [h.pos + 0.035 * t, h.pos - 0.035 * t, h.pos - 0.02 * t - 0.025 * n, h.pos + 0.02 * t - 0.025 * n];
        let mut s = String::new();
        for q in pts {
            let _ = write!(s, "{:.1},{:.1} ", v.x(q.x), v.y(q.y));
        }
        let goal = h.id == p.goal_hold;
        g = g.add(
            Polygon::new()
                .set("points", s)
                .set("fill", if goal { "#d62728" } else { "#8c6d46" })
                .set("stroke", "#3b2f1e"),
        );
        let tip = h.pos + 0.04 * n;
        g = g.add(
            Line::new()
                .set("x1", v.x(h.pos.x))
                .set("y1", v.y(h.pos.y))
                .set("x2", v.x(tip.x))
                .set("y2", v.y(tip.y))
                .set("stroke", "#3b2f1e")
                .set("stroke-width", 1),
        );
        // The goal's label sits outside its ring.
        let (label, dx, dy) = if goal { (format!("{} goal", h.id), 19.0, 20.0) } else { (h.id.to_string(), 6.0, 14.0) };
        g = g.add(
            Text::new(label)
                .set("x", v.x(h.pos.x) + dx)
                .set("y", v.y(h.pos.y) + dy)
                .set("font-size", if goal { 12 } else { 10 })
                .set("font-weight", if goal { "bold" } else { "normal" })
                .set("font-family", "sans-serif")
                .set("fill", if goal { "#d62728" } else { "#555" }),
        );
        if goal {
            g = g.add(
                Circle::new()
                    .set("cx", v.x(h.pos.x))
                    .set("cy", v.y(h.pos.y))
                    .set("r", 16)
                    .set("fill", "none")
                    .set("stroke", "#d62728")
                    .set("stroke-width", 2),
            );
        }
    }
    g
}

/// Width of the side panel with the legend, scale bar and down-slope arrow (px).
pub(crate) const PANEL: f64 = 240.0;

pub(crate) fn text(s: impl Into<String>, x: f64, y: f64, size: f64, colour: &str) -> Text {
    Text::new(s.into())
        .set("x", x)
        .set("y", y)
        .set("font-size", size)
        .set("font-family", "sans-serif")
        .set("fill", colour)
}

pub(crate) fn line_px(x1: f64, y1: f64, x2: f64, y2: f64, colour: &str, width: f64) -> Line {
    Line::new()
        .set("x1", x1)
        .set("y1", y1)
        .set("x2", x2)
        .set("y2", y2)
        .set("stroke", colour)
        .set("stroke-width", width)
        .set("stroke-linecap", "round")
}

/// The side panel: legend, 0.5 m scale bar, down-slope (gravity) arrow, incline and friction.
pub(crate) fn panel(problem: &Problem, x0: f64, h: f64, motions: usize) -> Group {
    let mut g =
        Group::new().add(Rectangle::new().set("x", x0).set("width", PANEL).set("height", h).set("fill", "#fbf9f5"));
    let x = x0 + 14.0;
    let mut y = 30.0;
    g = g.add(text("Legend", x, y, 14.0, "#222"));
    let rows: [(&str, &str, bool); 6] = [
        ("#555555", "start pose", false),
        ("#7f9fbf", "robot at each 4-hold stance, numbered", false),
        ("#1f77b4", "final pose (goal grasped)", false),
        ("#ff7f0e", "grasp: released hold -> new hold", true),
        ("#8c6d46", "hold (tick: ledge normal)", false),
        ("#d62728", "goal hold", false),
    ];
    for (colour, label, arrow) in rows {
        y += 22.0;
        if arrow {
            g = g.add(line_px(x, y - 4.0, x + 18.0, y - 4.0, colour, 2.0));
        } else {
            g = g.add(
                Rectangle::new().set("x", x).set("y", y - 11.0).set("width", 18).set("height", 12).set("fill", colour),
            );
        }
        g = g.add(text(label, x + 26.0, y, 11.0, "#222"));
    }
    y += 36.0;
    let bar = 0.5 * SCALE;
    g = g
        .add(line_px(x, y, x + bar.min(PANEL - 30.0), y, "#222", 2.0))
        .add(line_px(x, y - 5.0, x, y + 5.0, "#222", 2.0))
        .add(line_px(x + bar, y - 5.0, x + bar, y + 5.0, "#222", 2.0))
        .add(text("0.5 m", x + bar / 2.0 - 14.0, y - 8.0, 11.0, "#222"));
    y += 30.0;
    g = g
        .add(line_px(x + 10.0, y, x + 10.0, y + 50.0, "#222", 2.0))
        .add(line_px(x + 4.0, y + 40.0, x + 10.0, y + 50.0, "#222", 2.0))
        .add(line_px(x + 16.0, y + 40.0, x + 10.0, y + 50.0, "#222", 2.0))
        .add(text("down-slope: gravity's", x + 28.0, y + 20.0, 11.0, "#222"))
        .add(text("in-plane part, g sin(incline)", x + 28.0, y + 34.0, 11.0, "#222"));
    y += 80.0;
    g = g
        .add(text(
            format!(
                "incline {:.0} deg, friction {}",
                problem.terrain.incline().to_degrees(),
                problem.terrain.friction()
            ),
            x,
            y,
            11.0,
            "#222",
        ))
        .add(text(format!("{motions} motions; up the page is up the slope"), x, y + 16.0, 11.0, "#222"));
    g
}
