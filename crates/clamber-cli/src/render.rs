//! `clamber render`: SVG pictures of a plan (terrain, holds, the robot at each stance) and its animation.

use crate::CliError;
use clamber::model::{Config, Problem, Robot, Vector2};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use svg::Document;
use svg::node::element::{Animate, Circle, Group, Line, Polygon, Rectangle, Text};

/// Arguments of `clamber render`.
#[derive(clap::Args)]
pub struct Args {
    /// Plan file (JSON); a problem file also works (terrain and start only).
    plan: PathBuf,
    /// Output picture (SVG).
    #[arg(long)]
    out: PathBuf,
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

fn robot_group(robot: &Robot, q: &Config, v: &View, colour: &str, opacity: f64) -> Group {
    let pose = robot.forward(q);
    let mut g = Group::new().set("opacity", opacity);
    let w = 2.0 * robot.link_radius() * SCALE;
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
            .set("fill-opacity", 0.5)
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
        g = g.add(
            Text::new(h.id.to_string())
                .set("x", v.x(h.pos.x) + 6.0)
                .set("y", v.y(h.pos.y) + 14.0)
                .set("font-size", 10)
                .set("font-family", "sans-serif")
                .set("fill", "#555"),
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

/// Runs `clamber render`.
pub fn run(a: Args) -> Result<ExitCode, CliError> {
    // A plan file, or a bare problem.
    let (problem, motions, title) = match crate::verify::read_plan(&a.plan) {
        Ok(f) => {
            let p = Problem::from_spec(&f.problem, Path::new("."), &a.plan.display().to_string())?;
            let title = format!("{}: {} ({}), {} motions", p.name, f.planner.name, f.status, f.motions.len());
            (p, f.motions, title)
        }
        Err(_) => {
            let p = clamber::load_problem(&a.plan)?;
            let t = format!("{} ({} holds)", p.name, p.terrain.holds().len());
            (p, Vec::new(), t)
        }
    };
    if !(a.seconds.is_finite() && a.seconds > 0.0 && a.seconds <= 86_400.0) {
        return Err(CliError::Usage(format!("--seconds must be in (0, 86400], got {}", a.seconds)));
    }
    crate::output::prepare("--out", &a.out, &[a.plan.as_path()], &["svg"])?;
    if let Some(p) = &a.animate {
        crate::output::prepare("--animate", p, &[a.plan.as_path(), a.out.as_path()], &["svg"])?;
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
    let mut doc = Document::new()
        .set("viewBox", (0, 0, w, h))
        .set("width", w)
        .set("height", h)
        .add(background.clone())
        .add(terrain_group(&problem, &v));
    // The robot at the start and at the end of every motion (one configuration per stance).
    let mut frames: Vec<Config> = problem.start_config.into_iter().collect();
    frames.extend(motions.iter().filter_map(|m| m.waypoints.last().copied()));
    let n = frames.len().max(1);
    for (i, q) in frames.iter().enumerate() {
        let last = i + 1 == n;
        let colour = if i == 0 {
            "#555555"
        } else if last {
            "#1f77b4"
        } else {
            "#7f9fbf"
        };
        doc = doc.add(robot_group(&problem.robot, q, &v, colour, if i == 0 || last { 0.9 } else { 0.35 }));
    }
    doc = doc.add(caption.clone());
    crate::output::write(&a.out, doc.to_string().as_bytes())?;
    crate::say!("picture written to {}", a.out.display());
    if let Some(path) = &a.animate {
        let all: Vec<Config> = motions.iter().flat_map(|m| m.waypoints.iter().copied()).collect();
        if all.is_empty() {
            return Err(CliError::Usage("--animate needs a plan with motions".into()));
        }
        let step = all.len().div_ceil(600).max(1);
        let keys: Vec<&Config> =
            all.iter().step_by(step).chain(std::iter::once(all.last().expect("non-empty"))).collect();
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
                let mut line =
                    Line::new().set("stroke", "#1f77b4").set("stroke-width", width).set("stroke-linecap", "round");
                line = line.add(anim("x1", poses.iter().map(|p| v.x(ends(p).0.x)).collect()));
                line = line.add(anim("y1", poses.iter().map(|p| v.y(ends(p).0.y)).collect()));
                line = line.add(anim("x2", poses.iter().map(|p| v.x(ends(p).1.x)).collect()));
                line = line.add(anim("y2", poses.iter().map(|p| v.y(ends(p).1.y)).collect()));
                g = g.add(line);
            }
        }
        let mut c = Circle::new()
            .set("r", problem.robot.chassis_radius() * SCALE)
            .set("fill", "#1f77b4")
            .set("fill-opacity", 0.5)
            .set("stroke", "#1f77b4");
        c = c.add(anim("cx", poses.iter().map(|p| v.x(p.chassis.x)).collect()));
        c = c.add(anim("cy", poses.iter().map(|p| v.y(p.chassis.y)).collect()));
        g = g.add(c);
        let doc = Document::new()
            .set("viewBox", (0, 0, w, h))
            .set("width", w)
            .set("height", h)
            .add(background)
            .add(terrain_group(&problem, &v))
            .add(g)
            .add(caption);
        crate::output::write(path, doc.to_string().as_bytes())?;
        crate::say!("animation ({} frames, {:.0} s) written to {}", keys.len(), a.seconds, path.display());
    }
    Ok(ExitCode::SUCCESS)
}
