//! Values several commands take, checked the same way (the goal-distance weight, time limits, classifiers),
//! and the flag that sets each planner settings field, for messages in the words of the command line.

use crate::CliError;

/// A `--heuristic-weight`: in `[0, MAX_HEURISTIC_WEIGHT]`, when given (a larger weight overflows the search's
/// costs).
pub fn heuristic_weight(weight: Option<f64>) -> Result<Option<f64>, CliError> {
    use clamber::search::MAX_HEURISTIC_WEIGHT;
    match weight {
        Some(w) if !(0.0..=MAX_HEURISTIC_WEIGHT).contains(&w) => Err(CliError::Usage(format!(
            "--heuristic-weight must be in [0, {MAX_HEURISTIC_WEIGHT}], got {}",
            clamber::model::error::show(w)
        ))),
        w => Ok(w),
    }
}

/// A `--time-limit` in seconds: positive, finite, at most 10^7 s.
pub fn time_limit(seconds: Option<f64>) -> Result<Option<std::time::Duration>, CliError> {
    match seconds {
        None => Ok(None),
        Some(s) if s > 0.0 && s <= 1e7 => Ok(Some(std::time::Duration::from_secs_f64(s))),
        Some(s) => Err(CliError::Usage(format!(
            "--time-limit must be in (0, 10000000] seconds, got {}",
            clamber::model::error::show(s)
        ))),
    }
}

/// A classifier error in the words of the command line (`--classifier NAME: ...` for an unknown name).
pub fn classifier_error(e: &clamber::classifier::ChoiceError) -> CliError {
    match e {
        clamber::classifier::ChoiceError::Unknown(_) => CliError::Usage(format!("--{e}")),
        e => CliError::Usage(e.to_string()),
    }
}

/// A shipped classifier by name, or a model file.
pub fn load_classifier(name: &str) -> Result<clamber::learn::ModelFile, CliError> {
    clamber::classifier::load_model(name).map_err(|e| classifier_error(&e))
}

/// A wall height of `clamber bench --heights`: in (0, 1000] m, for every suite (a suite skips a wall it cannot
/// make, so a height out of range would be reported as nothing at all).
pub fn wall_height(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(h) if h > 0.0 && h <= 1000.0 => Ok(h),
        Ok(h) => Err(format!("must be in (0, 1000] m, got {h}")),
        Err(_) => Err(format!("`{s}` is not a height in metres")),
    }
}

/// Parses `A,B` as two finite numbers (a `--gap FROM,TO`, say).
pub fn pair(s: &str) -> Result<(f64, f64), String> {
    let number = |t: &str| t.trim().parse::<f64>().ok().filter(|v| v.is_finite());
    match s.split_once(',') {
        Some((a, b)) => match (number(a), number(b)) {
            (Some(a), Some(b)) => Ok((a, b)),
            _ => Err(format!("`{s}` is not two finite numbers A,B")),
        },
        None => Err(format!("`{s}` is not two numbers A,B (a comma between them)")),
    }
}

/// A flag's name from the settings or generator field it sets: `route.segment_length` is `--segment-length`,
/// `normal_spread_deg` is `--normal-spread`.
pub fn flag_of(field: &str) -> String {
    let name = field.rsplit('.').next().unwrap_or(field);
    match name {
        "wall_clock_s" => "--time-limit".into(),
        "goal_heuristic_weight" => "--heuristic-weight".into(),
        "segment_tie_break" => "--no-segment-tie-break".into(),
        "staged_sampling" => "--no-staged-sampling".into(),
        "starting_witnesses" => "--no-starting-witnesses".into(),
        "predict_connectability" => "--no-connectability".into(),
        "normal_spread_deg" => "--normal-spread".into(),
        name => format!("--{}", name.replace('_', "-")),
    }
}

/// A settings error in the words of the command line: the field named by its flag.
pub fn settings_message(e: &clamber::search::SettingsError) -> String {
    format!("invalid settings: {} must be {}, got {}", flag_of(e.field), e.rule, e.value)
}
