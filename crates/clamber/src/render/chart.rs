//! Charts of benchmark results (SVG): the paper's Fig. 2 (time per problem and planner, with the phases'
//! shares) and the scaling suite's time and memory against wall height. The bench crate fills them.

use crate::search::PhaseTimes;
use svg::Document;
use svg::node::element::{Line, Rectangle, Text};

/// One run in a [`phase_chart`]: its group (a problem), its contender and its phase times.
#[derive(Debug, Clone, PartialEq)]
pub struct ChartRun {
    /// The group on the horizontal axis (a problem's name).
    pub group: String,
    /// The bar within the group (a contender's label).
    pub contender: String,
    /// Its times.
    pub time_s: PhaseTimes,
}

/// One run in a [`scaling_chart`].
#[derive(Debug, Clone, PartialEq)]
pub struct ScalingPoint {
    /// The contender's label.
    pub contender: String,
    /// The wall's height (m).
    pub height: f64,
    /// Its total time (s).
    pub time_s: f64,
    /// Its peak memory (MB), if measured.
    pub peak_mb: Option<f64>,
    /// Whether it found a plan.
    pub found: bool,
}

/// The median of `v` (NaN when empty).
pub fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 { v[n / 2] } else { (v[n / 2 - 1] + v[n / 2]) / 2.0 }
}

/// Fig. 2: per problem and planner, the mean total time on a log axis with min-max whiskers (top), and
/// beneath it, on a linear 0-100% axis, how the mean time splits into phases. A log axis cannot show a sum
/// of parts truthfully, so the parts are shares of their own bar.
pub fn phase_chart(problems: &[String], names: &[String], runs: &[ChartRun]) -> String {
    let colours = ["#4e79a7", "#f28e2b", "#59a14f", "#bab0ac"];
    let (bar_w, gap, left, top, h, share_h) = (22.0, 30.0, 70.0, 40.0, 260.0, 110.0);
    let share_top = top + h + 70.0;
    let height = share_top + share_h + 60.0;
    let group_w = names.len() as f64 * bar_w + gap;
    let width = left + problems.len() as f64 * group_w + 180.0;
    let all: Vec<f64> = runs.iter().map(|r| r.time_s.total.max(1e-3)).collect();
    let (lo, hi) =
        (1e-2f64.min(all.iter().copied().fold(f64::INFINITY, f64::min)), all.iter().copied().fold(1.0, f64::max) * 1.5);
    let y = |t: f64| top + h * (1.0 - (t.max(lo).ln() - lo.ln()) / (hi.ln() - lo.ln()));
    let ys = |f: f64| share_top + share_h * (1.0 - f);
    let label = |s: String, x: f64, y: f64, size: f64| {
        Text::new(s).set("x", x).set("y", y).set("font-size", size).set("font-family", "sans-serif")
    };
    let mut doc = Document::new().set("viewBox", (0, 0, width, height)).set("width", width).set("height", height);
    doc = doc.add(Rectangle::new().set("width", width).set("height", height).set("fill", "white"));
    doc = doc.add(label(
        "mean total planning time (s, log scale); whiskers: min and max over seeds".into(),
        10.0,
        20.0,
        13.0,
    ));
    doc = doc.add(label("share of the mean time per phase (linear, 0-100%)".into(), 10.0, share_top - 12.0, 13.0));
    let mut t = lo;
    while t <= hi {
        doc = doc.add(
            Line::new().set("x1", left).set("x2", width - 170.0).set("y1", y(t)).set("y2", y(t)).set("stroke", "#ddd"),
        );
        doc = doc.add(label(format!("{t}"), 5.0, y(t) + 4.0, 10.0));
        t *= 10.0;
    }
    for f in [0.0, 0.5, 1.0] {
        doc = doc.add(
            Line::new()
                .set("x1", left)
                .set("x2", width - 170.0)
                .set("y1", ys(f))
                .set("y2", ys(f))
                .set("stroke", "#ddd"),
        );
        doc = doc.add(label(format!("{:.0}%", 100.0 * f), 5.0, ys(f) + 4.0, 10.0));
    }
    for (pi, pr) in problems.iter().enumerate() {
        let x0 = left + pi as f64 * group_w;
        doc = doc.add(label(pr.clone(), x0, top + h + 18.0, 12.0));
        for (ni, n) in names.iter().enumerate() {
            let g: Vec<&ChartRun> = runs.iter().filter(|r| &r.contender == n && &r.group == pr).collect();
            if g.is_empty() {
                continue;
            }
            let k = g.len() as f64;
            let phases = [
                g.iter().map(|r| r.time_s.sampling).sum::<f64>() / k,
                g.iter().map(|r| r.time_s.classifier).sum::<f64>() / k,
                g.iter().map(|r| r.time_s.planning).sum::<f64>() / k,
                g.iter().map(|r| r.time_s.other).sum::<f64>() / k,
            ];
            let total: f64 = phases.iter().sum();
            let x = x0 + ni as f64 * bar_w;
            doc = doc.add(
                Rectangle::new()
                    .set("x", x)
                    .set("y", y(total.max(lo)))
                    .set("width", bar_w - 3.0)
                    .set("height", (y(lo) - y(total.max(lo))).max(0.5))
                    .set("fill", "#6b8fb5"),
            );
            // Phase shares on their own linear axis.
            let mut acc = 0.0;
            for (c, v) in phases.iter().enumerate() {
                let f = if total > 0.0 { v / total } else { 0.0 };
                doc = doc.add(
                    Rectangle::new()
                        .set("x", x)
                        .set("y", ys(acc + f))
                        .set("width", bar_w - 3.0)
                        .set("height", (ys(acc) - ys(acc + f)).max(0.0))
                        .set("fill", colours[c]),
                );
                acc += f;
            }
            let (mn, mx) = (
                g.iter().map(|r| r.time_s.total).fold(f64::INFINITY, f64::min),
                g.iter().map(|r| r.time_s.total).fold(0.0, f64::max),
            );
            let cx = x + (bar_w - 3.0) / 2.0;
            doc = doc
                .add(Line::new().set("x1", cx).set("x2", cx).set("y1", y(mn)).set("y2", y(mx)).set("stroke", "black"));
            doc = doc.add(label(format!("{}", ni + 1), cx - 3.0, top + h + 32.0, 9.0));
            doc = doc.add(label(format!("{}", ni + 1), cx - 3.0, share_top + share_h + 14.0, 9.0));
        }
    }
    for (ni, n) in names.iter().enumerate() {
        doc = doc.add(label(format!("{}: {n}", ni + 1), width - 165.0, top + 14.0 * ni as f64, 10.0));
    }
    for (c, name) in ["sampling", "classifier", "planning", "other"].iter().enumerate() {
        let yy = share_top + 14.0 * c as f64;
        doc = doc.add(
            Rectangle::new()
                .set("x", width - 165.0)
                .set("y", yy - 9.0)
                .set("width", 10)
                .set("height", 10)
                .set("fill", colours[c]),
        );
        doc = doc.add(label(name.to_string(), width - 150.0, yy, 10.0));
    }
    doc.to_string()
}

/// `scaling.svg`: median time (log scale) and median peak memory against wall height, one line per
/// contender, min-max whiskers; a failed run counts at its time.
pub fn scaling_chart(heights: &[f64], planners: &[String], runs: &[ScalingPoint]) -> String {
    let colours = ["#4e79a7", "#e15759", "#59a14f", "#f28e2b", "#76b7b2", "#af7aa1"];
    let (left, top, w, h, gap) = (70.0, 40.0, 420.0, 240.0, 90.0);
    let width = left + 2.0 * w + gap + 240.0;
    let height = top + h + 70.0;
    let hmax = heights.iter().copied().fold(1.0, f64::max) * 1.05;
    let x = |panel: usize, v: f64| left + panel as f64 * (w + gap) + w * v / hmax;
    let times: Vec<f64> = runs.iter().map(|r| r.time_s.max(1e-3)).collect();
    let (tlo, thi) = (
        10f64.powf(times.iter().copied().fold(1.0, f64::min).log10().floor()),
        10f64.powf(times.iter().copied().fold(1.0, f64::max).log10().ceil()),
    );
    let ty = |t: f64| top + h * (1.0 - (t.max(tlo).ln() - tlo.ln()) / (thi.ln() - tlo.ln()));
    let mmax = runs.iter().filter_map(|r| r.peak_mb).fold(100.0, f64::max) * 1.1;
    let my = |m: f64| top + h * (1.0 - m / mmax);
    let label = |s: String, x: f64, y: f64, size: f64| {
        Text::new(s).set("x", x).set("y", y).set("font-size", size).set("font-family", "sans-serif")
    };
    let line = |x1: f64, y1: f64, x2: f64, y2: f64, colour: &str| {
        Line::new().set("x1", x1).set("y1", y1).set("x2", x2).set("y2", y2).set("stroke", colour.to_owned())
    };
    let mut doc = Document::new().set("viewBox", (0, 0, width, height)).set("width", width).set("height", height);
    doc = doc.add(Rectangle::new().set("width", width).set("height", height).set("fill", "white"));
    doc = doc.add(label("median time (s, log scale), min-max whiskers".into(), left, 20.0, 13.0));
    doc = doc.add(label("median peak memory (MB)".into(), left + w + gap, 20.0, 13.0));
    let mut t = tlo;
    while t <= thi * 1.0001 {
        doc = doc.add(line(left, ty(t), left + w, ty(t), "#ddd"));
        doc = doc.add(label(format!("{t}"), 10.0, ty(t) + 4.0, 10.0));
        t *= 10.0;
    }
    for k in 0..=4 {
        let m = mmax * k as f64 / 4.0;
        doc = doc.add(line(left + w + gap, my(m), left + 2.0 * w + gap, my(m), "#ddd"));
        doc = doc.add(label(format!("{m:.0}"), left + w + gap - 40.0, my(m) + 4.0, 10.0));
    }
    for panel in 0..2 {
        doc = doc.add(line(x(panel, 0.0), top + h, x(panel, hmax), top + h, "black"));
        for &hh in heights {
            doc = doc.add(label(format!("{hh}"), x(panel, hh) - 8.0, top + h + 16.0, 10.0));
        }
        doc = doc.add(label("wall height (m)".into(), x(panel, hmax / 2.0) - 40.0, top + h + 34.0, 11.0));
    }
    for (pi, p) in planners.iter().enumerate() {
        let colour = colours[pi % colours.len()];
        let mut prev: [Option<(f64, f64)>; 2] = [None, None];
        for &hh in heights {
            let g: Vec<&ScalingPoint> = runs.iter().filter(|r| &r.contender == p && r.height == hh).collect();
            if g.is_empty() {
                continue;
            }
            let mut t: Vec<f64> = g.iter().map(|r| r.time_s.max(1e-3)).collect();
            let (tmin, tmax) = (t.iter().copied().fold(f64::INFINITY, f64::min), t.iter().copied().fold(0.0, f64::max));
            let tm = median(&mut t);
            let mut m: Vec<f64> = g.iter().filter_map(|r| r.peak_mb).collect();
            let mm = median(&mut m);
            let ok = g.iter().filter(|r| r.found).count();
            let points = [(x(0, hh), ty(tm)), (x(1, hh), if mm.is_nan() { f64::NAN } else { my(mm) })];
            doc = doc.add(line(points[0].0, ty(tmin), points[0].0, ty(tmax), colour));
            for (k, &(px, py)) in points.iter().enumerate() {
                if py.is_nan() {
                    continue;
                }
                if let Some((qx, qy)) = prev[k] {
                    doc = doc.add(line(qx, qy, px, py, colour).set("stroke-width", 2));
                }
                prev[k] = Some((px, py));
                // A filled dot: every run found a plan; a hollow one: some did not.
                let fill = if ok == g.len() { colour } else { "white" };
                doc = doc.add(
                    svg::node::element::Circle::new()
                        .set("cx", px)
                        .set("cy", py)
                        .set("r", 4)
                        .set("fill", fill)
                        .set("stroke", colour),
                );
            }
        }
        let ly = top + 14.0 * pi as f64;
        let lx = left + 2.0 * w + gap + 20.0;
        doc = doc.add(line(lx, ly - 4.0, lx + 20.0, ly - 4.0, colour).set("stroke-width", 2));
        doc = doc.add(label(p.clone(), lx + 26.0, ly, 11.0));
    }
    let ly = top + 14.0 * planners.len() as f64 + 10.0;
    doc = doc.add(label("hollow dot: not every run found a plan".into(), left + 2.0 * w + gap + 20.0, ly, 10.0));
    doc.to_string()
}
