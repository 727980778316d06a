//! The flags' settings: which a planner ignores, and errors in the words of the command line.

use super::*;
use clap::Parser;

#[derive(clap::Parser)]
struct Cli {
    #[command(flatten)]
    search: SearchArgs,
}

fn ignored(args: &[&str], planner: PlannerKind) -> Vec<String> {
    Cli::parse_from(std::iter::once("clamber").chain(args.iter().copied())).search.ignored(planner)
}

#[test]
fn ignored_flags_follow_the_planners_settings_types() {
    assert_eq!(
        ignored(&["--prior", "0.2", "--segment-length", "0.4"], PlannerKind::Basic),
        ["--prior", "--segment-length"]
    );
    assert!(ignored(&["--prior", "0.2", "--segment-length", "0.4"], PlannerKind::Route).is_empty());
    assert_eq!(ignored(&["--explore-budget", "5"], PlannerKind::Pruned), ["--explore-budget"]);
    // Fuzzy-MSP's further witnesses use the low budget; every planner sizes hard motions' PRM budgets.
    assert!(ignored(&["--explore-budget", "5", "--no-connectability"], PlannerKind::Fuzzy).is_empty());
    assert!(ignored(&["--no-connectability"], PlannerKind::Basic).is_empty());
    assert_eq!(ignored(&["--heuristic-weight", "1"], PlannerKind::Pruned), ["--heuristic-weight"]);
    // Replanning's detour needs a classifier: Basic-MSP's replanning plans the rest again at once.
    assert!(ignored(&["--repair-max-effort-s", "1"], PlannerKind::Fuzzy).is_empty());
    assert_eq!(ignored(&["--repair-max-effort-s", "1"], PlannerKind::Basic), ["--repair-max-effort-s"]);
}

#[test]
fn settings_errors_name_the_flags() {
    let message = |s: MspSettings| settings_message(&s.validate().unwrap_err());
    let d = MspSettings::default();
    let route = |r: RouteSettings| MspSettings { route: r, ..d };
    assert_eq!(
        message(route(RouteSettings { second_segment_length: -1.0, ..d.route })),
        "invalid settings: --second-segment-length must be finite and non-negative (0: one relay), got -1"
    );
    for bad in [0.5, -1.0, f64::NAN, f64::INFINITY] {
        assert!(
            message(route(RouteSettings { relay_effort_ratio: bad, ..d.route }))
                .starts_with("invalid settings: --relay-effort-ratio must be 0 (no race) or in [1, 1e6], got"),
            "{bad}"
        );
    }
    for good in [0.0, 1.0, 1.25] {
        assert!(route(RouteSettings { relay_effort_ratio: good, ..d.route }).validate().is_ok(), "{good}");
    }
    assert_eq!(message(MspSettings { max_graph: 0, ..d }), "invalid settings: --max-graph must be positive, got 0");
    assert_eq!(message(MspSettings { prior: 7.0, ..d }), "invalid settings: --prior must be in (0, 1), got 7");
    assert_eq!(
        message(MspSettings { wall_clock_s: Some(-1.0), ..d }),
        "invalid settings: --time-limit must be in (0, 10000000] s (about 115 days), got -1"
    );
}
