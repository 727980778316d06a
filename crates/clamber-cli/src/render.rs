//! `clamber render`: pictures of a plan: a static SVG (terrain, holds, the robot at each 4-hold stance,
//! numbered, with every grasp drawn as an arrow), an animated SVG, and an interactive HTML player
//! ([`crate::viewer`]).

use crate::CliError;
use clamber::model::{Config, Problem, Robot, Vector2};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use svg::Document;
use svg::node::element::{Animate, Circle, Group, Line, Polygon, Rectangle, Text};

/// Arguments of `clamber render`.
#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Plan file (JSON); a problem file also works (terrain and start only).
    plan: PathBuf,
    /// Output picture (SVG; `-` for standard output).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Write an interactive player of the plan here: one self-contained HTML page (no network needed).
    #[arg(long)]
    html: Option<PathBuf>,
    /// Also write an animated SVG of the whole motion here.
    #[arg(long)]
    animate: Option<PathBuf>,
    /// Animation length (s).
    #[arg(long, default_value_t = 20.0)]
    seconds: f64,
}

const SCALE: f64 = 400.0; // pixels per metre

struct View {
    min: Vector2<f64>,
    max: Vector2<f64>,
}

impl View {
    fn x(&self, v: f64) -> f64 {
        (v - self.min.x) * SCALE
    }
    fn y(&self, v: f64) -> f64 {
        (self.max.y - v) * SCALE
    }
    fn size(&self) -> (f64, f64) {
        ((self.max.x - self.min.x) * SCALE, (self.max.y - self.min.y) * SCALE)
    }
}

/// The robot at `q`: links as capsules of their real width, or (`light`) as thin lines with an unfilled
/// chassis, so that many poses can overlap and stay readable.
fn robot_group(robot: &Robot, q: &Config, v: &View, colour: &str, opacity: f64, light: bool) -> Group {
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

fn terrain_group(p: &Problem, v: &View) -> Group {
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
const PANEL: f64 = 240.0;

fn text(s: impl Into<String>, x: f64, y: f64, size: f64, colour: &str) -> Text {
    Text::new(s.into())
        .set("x", x)
        .set("y", y)
        .set("font-size", size)
        .set("font-family", "sans-serif")
        .set("fill", colour)
}

fn line_px(x1: f64, y1: f64, x2: f64, y2: f64, colour: &str, width: f64) -> Line {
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
fn panel(problem: &Problem, x0: f64, h: f64, motions: usize) -> Group {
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

/// The static picture: terrain, the robot at the start and at every 4-hold stance (numbered), the final pose,
/// and an arrow per grasp from the released hold to the new one, labelled with its motion and limb.
fn static_picture(
    problem: &Problem,
    motions: &[clamber::search::Motion],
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
        let hold_pos = |id: Option<clamber::model::HoldId>| id.and_then(|id| problem.terrain.hold(id)).map(|h| h.pos);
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

/// Runs `clamber render`.
pub fn run(a: Args) -> Result<ExitCode, CliError> {
    if !(a.seconds.is_finite() && a.seconds > 0.0 && a.seconds <= 86_400.0) {
        return Err(CliError::Usage(format!("--seconds must be in (0, 86400], got {}", a.seconds)));
    }
    if a.out.is_none() && a.animate.is_none() && a.html.is_none() {
        return Err(CliError::Usage(
            "nothing to write: give --out FILE.svg, --animate FILE.svg or --html FILE.html".into(),
        ));
    }
    let mut taken: Vec<&Path> = vec![a.plan.as_path()];
    for (flag, path, ext) in [("--out", &a.out, "svg"), ("--animate", &a.animate, "svg"), ("--html", &a.html, "html")] {
        if let Some(p) = path {
            crate::output::prepare(flag, p, &taken, &[ext])?;
            taken.push(p);
        }
    }
    // A plan file, or a bare problem.
    let (problem, motions, title, stats) = match crate::verify::read_plan(&a.plan) {
        Ok(f) => {
            let p = Problem::from_spec(&f.problem, Path::new("."), &a.plan.display().to_string())?;
            let title = format!("{}: {} ({}), {} motions", p.name, f.planner.name, f.status, f.motions.len());
            let stats = serde_json::to_value(f.stats).unwrap_or_default();
            (p, f.motions, title, stats)
        }
        Err(plan_error) => {
            // Not a plan: a problem, unless the file says it is a plan (then the plan's error is the useful one).
            let head = {
                use std::io::Read;
                let mut buf = Vec::new();
                if let Ok(f) = clamber::model::io::open_regular(&a.plan) {
                    let _ = f.take(4096).read_to_end(&mut buf);
                }
                String::from_utf8_lossy(&buf).into_owned()
            };
            if head.contains("clamber-plan/") {
                return Err(plan_error);
            }
            let p = clamber::load_problem(&a.plan)?;
            let t = format!("{} ({} holds)", p.name, p.terrain.holds().len());
            (p, Vec::new(), t, serde_json::Value::Null)
        }
    };
    if a.animate.is_some() && motions.iter().all(|m| m.waypoints.is_empty()) {
        return Err(CliError::Usage("--animate needs a plan with motions".into()));
    }
    if let Some(path) = &a.html {
        let page = crate::viewer::page(&problem, &motions, &title, stats);
        crate::output::write(path, page.as_bytes())?;
        crate::output::note(path, format_args!("player ({} bytes) written to {}", page.len(), path.display()));
    }
    // The picture covers every hold on a wall of at most MAX_HOLDS_DRAWN holds; on a larger one, the part
    // around the plan (or the start stance and the goal), so that the file stays small.
    const MAX_HOLDS_DRAWN: usize = 20_000;
    let mut min = Vector2::repeat(f64::INFINITY);
    let mut max = Vector2::repeat(f64::NEG_INFINITY);
    let mut grow = |p: Vector2<f64>| {
        min = min.inf(&p);
        max = max.sup(&p);
    };
    let holds = problem.terrain.holds();
    let cropped = holds.len() > MAX_HOLDS_DRAWN;
    if cropped {
        let focus = (0..4).filter_map(|l| problem.start_stance.hold(l)).chain(std::iter::once(problem.goal_hold));
        for id in focus {
            if let Some(h) = problem.terrain.hold(id) {
                grow(h.pos);
            }
        }
        for q in motions.iter().flat_map(|m| &m.waypoints) {
            grow(Vector2::new(q.x(), q.y()));
        }
    } else {
        holds.iter().for_each(|h| grow(h.pos));
    }
    let margin = Vector2::repeat(if cropped { 1.0 } else { 0.5 });
    let v = View { min: min - margin, max: max + margin };
    if cropped {
        let shown = holds
            .iter()
            .filter(|h| h.pos.x >= v.min.x && h.pos.x <= v.max.x && h.pos.y >= v.min.y && h.pos.y <= v.max.y)
            .count();
        if shown > MAX_HOLDS_DRAWN || v.size().0 * v.size().1 > 1e9 {
            return Err(CliError::Usage(format!(
                "{} holds lie around the plan ({shown} in view): too many to draw in one SVG",
                holds.len()
            )));
        }
        crate::say!("note: {} holds; drawing the {shown} around the start, the goal and the plan", holds.len());
    }
    let (w, h) = v.size();
    let background = Rectangle::new().set("width", w).set("height", h).set("fill", "#f4efe6");
    let caption = Text::new(format!("{title}; wall incline {:.0} deg", problem.terrain.incline().to_degrees()))
        .set("x", 10)
        .set("y", 20)
        .set("font-size", 14)
        .set("font-family", "sans-serif");
    if let Some(out) = &a.out {
        let doc = static_picture(&problem, &motions, &v, background.clone(), caption.clone());
        crate::output::write(out, doc.to_string().as_bytes())?;
        crate::output::note(out, format_args!("picture written to {}", out.display()));
    }
    if let Some(path) = &a.animate {
        let all: Vec<Config> = motions.iter().flat_map(|m| m.waypoints.iter().copied()).collect();
        let Some(&last) = all.last() else {
            return Err(CliError::Usage("--animate needs a plan with motions".into()));
        };
        let step = all.len().div_ceil(600).max(1);
        let keys: Vec<&Config> = all.iter().step_by(step).chain(std::iter::once(&last)).collect();
        let dur = format!("{}s", a.seconds);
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
                let ends = |p: &clamber::model::Pose| {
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
        let doc = Document::new()
            .set("viewBox", (0, 0, w + PANEL, h))
            .set("width", w + PANEL)
            .set("height", h)
            .add(background)
            .add(terrain_group(&problem, &v))
            .add(g)
            .add(caption)
            .add(panel(&problem, w, h, motions.len()));
        crate::output::write(path, doc.to_string().as_bytes())?;
        crate::output::note(
            path,
            format_args!("animation ({} frames, {:.0} s) written to {}", keys.len(), a.seconds, path.display()),
        );
    }
    Ok(ExitCode::SUCCESS)
}
