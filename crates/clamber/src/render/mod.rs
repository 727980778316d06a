//! Pictures of problems and plans: a static SVG (terrain, holds, the robot at each 4-hold stance, every grasp
//! as an arrow), an animated SVG, and an interactive HTML player that works offline; `clamber render` writes
//! them, and a notebook or a program can take the text.
//!
//! ```
//! let problem = clamber::shipped::problem("paper-4").unwrap();
//! let planned = clamber::plan_default(&problem).unwrap();
//! let scene = clamber::render::Scene::of_plan(&planned.file, "plan").unwrap();
//! assert!(scene.svg().unwrap().starts_with("<svg"));
//! assert!(scene.html().contains("<html"));
//! ```
//!
//! | file | what |
//! |---|---|
//! | `draw.rs` | the [`View`] and its scale, the robot, the terrain, the side panel |
//! | `picture.rs` | the static picture |
//! | `animation.rs` | the animated picture |
//! | [`chart`] | charts of benchmark results: Fig. 2, the scaling suite |
//! | `player.rs`, `player.html` | the HTML player: every frame computed here, drawn by the page's script |

mod animation;
pub mod chart;
mod draw;
mod picture;
mod player;

pub use draw::View;

use crate::model::{Problem, Vector2};
use crate::search::{Motion, PlanFile};
use std::path::Path;
use svg::node::element::{Rectangle, Text};

/// On a wall of more holds than this, pictures show the part around the plan (or the start and the goal).
pub const MAX_HOLDS_DRAWN: usize = 20_000;

/// Why a picture cannot be drawn.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RenderError {
    /// Too many holds around the plan for one SVG.
    #[error("{holds} holds lie around the plan ({shown} in view): too many to draw in one SVG")]
    TooManyHolds {
        /// Holds of the wall.
        holds: usize,
        /// Holds in the view.
        shown: usize,
    },
    /// An animation needs motions.
    #[error("an animation needs a plan with motions")]
    NoMotions,
    /// An animation's length must be in (0, 86400] s.
    #[error("an animation's length must be in (0, 86400] s, got {0}")]
    Seconds(f64),
}

/// What a picture shows: a problem, the motions of a plan of it (none for a bare problem), a title and the
/// plan's counters.
#[derive(Debug, Clone)]
pub struct Scene {
    /// The problem.
    pub problem: Problem,
    /// The plan's motions.
    pub motions: Vec<Motion>,
    /// The caption.
    pub title: String,
    /// The plan's counters (shown by the player), or null.
    pub stats: serde_json::Value,
    /// A wall without a route: the part of it the start reaches and the gap, drawn over the terrain.
    pub no_route: Option<crate::search::NoRoute>,
}

/// A plan file's `reason` in the few words of a caption.
fn short_reason(r: crate::search::NotFoundReason) -> &'static str {
    use crate::search::NotFoundReason as R;
    match r {
        R::Count => "a count ran out",
        R::WallClock => "the time limit ran out",
        R::Memory => "the node cap ran out",
        R::SearchSpace => "search space exhausted",
    }
}

impl Scene {
    /// The scene of a plan file; `origin` names it in errors.
    pub fn of_plan(file: &PlanFile, origin: &str) -> Result<Scene, crate::model::ModelError> {
        let problem = Problem::from_spec(&file.problem, Path::new("."), origin)?;
        let name = &file.planner.name;
        // A plan not found says which budget ran out, in a few words (the file's `reason`).
        let status = match file.reason.filter(|_| file.status == crate::search::PlanFileStatus::NotFound) {
            Some(r) => format!("{}: {}", file.status, short_reason(r)),
            None => file.status.to_string(),
        };
        // A plan not found shows its partial climb, when it has one.
        let (motions, title) = match (&file.partial, &file.no_route) {
            (_, Some(n)) => {
                (Vec::new(), format!("{}: {name} ({status}), no route above {:.2} m", problem.name, n.height))
            }
            // The climb, then a pose in its end stance, so that its last grasp is drawn to the hold it took.
            (Some(p), None) if file.motions.is_empty() => (
                p.motions
                    .iter()
                    .cloned()
                    .chain(
                        p.motions
                            .last()
                            .and_then(|m| m.waypoints.last())
                            .map(|&q| Motion { stance: p.stance, waypoints: vec![q] }),
                    )
                    .collect(),
                format!(
                    "{}: {name} ({status}), partial climb of {} motions to {:.2} m",
                    problem.name,
                    p.motions.len(),
                    p.height
                ),
            ),
            _ => (file.motions.clone(), format!("{}: {name} ({status}), {} motions", problem.name, file.motions.len())),
        };
        let stats = serde_json::to_value(file.stats).unwrap_or_default();
        Ok(Scene { problem, motions, title, stats, no_route: file.no_route.clone() })
    }

    /// The scene of a bare problem: its terrain and start.
    pub fn of_problem(problem: &Problem) -> Scene {
        let title = format!("{} ({} holds)", problem.name, problem.terrain.holds().len());
        Scene { problem: problem.clone(), motions: Vec::new(), title, stats: serde_json::Value::Null, no_route: None }
    }

    /// The part of the wall drawn: every hold on a wall of at most [`MAX_HOLDS_DRAWN`] holds; on a larger
    /// one the part around the plan (or the start stance and the goal), with the number of holds in it.
    pub fn view(&self) -> Result<(View, Option<usize>), RenderError> {
        let (problem, motions) = (&self.problem, &self.motions);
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
        if !cropped {
            return Ok((v, None));
        }
        let shown = holds
            .iter()
            .filter(|h| h.pos.x >= v.min.x && h.pos.x <= v.max.x && h.pos.y >= v.min.y && h.pos.y <= v.max.y)
            .count();
        if shown > MAX_HOLDS_DRAWN || v.size().0 * v.size().1 > 1e9 {
            return Err(RenderError::TooManyHolds { holds: holds.len(), shown });
        }
        Ok((v, Some(shown)))
    }

    fn frame(&self, v: &View) -> (Rectangle, Text) {
        let (w, h) = v.size();
        let background = Rectangle::new().set("width", w).set("height", h).set("fill", "#f4efe6");
        let incline = self.problem.terrain.incline().to_degrees();
        let caption = Text::new(format!("{}; wall incline {incline:.0} deg", self.title))
            .set("x", 10)
            .set("y", 20)
            .set("font-size", 14)
            .set("font-family", "sans-serif");
        (background, caption)
    }

    /// The static picture (SVG).
    pub fn svg(&self) -> Result<String, RenderError> {
        let (v, _) = self.view()?;
        let (background, caption) = self.frame(&v);
        let picture = picture::static_picture(&self.problem, &self.motions, &v, background, caption);
        Ok(match &self.no_route {
            Some(n) => picture::no_route_overlay(picture, &self.problem, n, &v),
            None => picture,
        }
        .to_string())
    }

    /// The animated picture (SVG) of `seconds`, and its number of key frames.
    pub fn animation(&self, seconds: f64) -> Result<(String, usize), RenderError> {
        if !(seconds.is_finite() && seconds > 0.0 && seconds <= 86_400.0) {
            return Err(RenderError::Seconds(seconds));
        }
        let (v, _) = self.view()?;
        let (background, caption) = self.frame(&v);
        animation::animation(&self.problem, &self.motions, &v, background, caption, seconds)
            .map(|(doc, keys)| (doc.to_string(), keys))
            .ok_or(RenderError::NoMotions)
    }

    /// The interactive player: one self-contained HTML page.
    pub fn html(&self) -> String {
        player::page(&self.problem, &self.motions, &self.title, self.stats.clone(), self.no_route.as_ref())
    }
}
