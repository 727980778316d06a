//! `clamber render`: pictures of a plan, drawn by [`clamber::render`]: a static SVG, an animated SVG, and an
//! interactive HTML player.

use crate::CliError;
use clamber::render::{RenderError, Scene};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `clamber render`.
#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Plan file (JSON); a problem file or a shipped problem's name also works (terrain and start only).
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

/// A plan file's scene, or a bare problem's.
fn scene(path: &Path) -> Result<Scene, CliError> {
    match crate::verify::read_plan(path) {
        Ok(f) => Ok(Scene::of_plan(&f, &path.display().to_string())?),
        Err(plan_error) => {
            // Not a plan: a problem, unless the file says it is a plan (then the plan's error is the useful one).
            let head = {
                use std::io::Read;
                let mut buf = Vec::new();
                if let Ok(f) = clamber::model::io::open_regular(path) {
                    let _ = f.take(4096).read_to_end(&mut buf);
                }
                String::from_utf8_lossy(&buf).into_owned()
            };
            if head.contains("clamber-plan/") {
                return Err(plan_error);
            }
            Ok(Scene::of_problem(&clamber::open_problem(path)?))
        }
    }
}

fn usage(e: RenderError) -> CliError {
    CliError::Usage(match e {
        RenderError::NoMotions => "--animate needs a plan with motions".into(),
        RenderError::Seconds(s) => format!("--seconds must be in (0, 86400], got {s}"),
        e => e.to_string(),
    })
}

/// Runs `clamber render`.
pub fn run(a: Args) -> Result<ExitCode, CliError> {
    if !(a.seconds.is_finite() && a.seconds > 0.0 && a.seconds <= 86_400.0) {
        return Err(usage(RenderError::Seconds(a.seconds)));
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
    let scene = scene(&a.plan)?;
    if a.animate.is_some() && scene.motions.iter().all(|m| m.waypoints.is_empty()) {
        return Err(usage(RenderError::NoMotions));
    }
    if let Some(path) = &a.html {
        let page = scene.html();
        crate::output::write(path, page.as_bytes())?;
        crate::output::note(path, format_args!("player ({} bytes) written to {}", page.len(), path.display()));
    }
    if a.out.is_none() && a.animate.is_none() {
        return Ok(ExitCode::SUCCESS);
    }
    if let (_, Some(shown)) = scene.view().map_err(usage)? {
        let holds = scene.problem.terrain.holds().len();
        crate::say!("note: {holds} holds; drawing the {shown} around the start, the goal and the plan");
    }
    if let Some(out) = &a.out {
        crate::output::write(out, scene.svg().map_err(usage)?.as_bytes())?;
        crate::output::note(out, format_args!("picture written to {}", out.display()));
    }
    if let Some(path) = &a.animate {
        let (doc, keys) = scene.animation(a.seconds).map_err(usage)?;
        crate::output::write(path, doc.as_bytes())?;
        let note = format!("animation ({keys} frames, {:.0} s) written to {}", a.seconds, path.display());
        crate::output::note(path, format_args!("{note}"));
    }
    Ok(ExitCode::SUCCESS)
}
