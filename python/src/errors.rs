//! clamber's errors as Python exceptions. The exception classes are defined in Python
//! (`python/clamber/errors.py`), where an exception can derive from both `ClamberError` and the built-in it
//! refines (`ValueError`, `OSError`); this file maps each Rust error to its class, with the attributes that
//! name what was wrong (`field`, `where`, `rule`, `motion`, `path`).

use clamber::learn::ModelFileError;
use clamber::learn::pipeline::PipelineError;
use clamber::model::ModelError;
use clamber::search::{PlanError, PlanFileError, SettingsError};
use pyo3::prelude::*;

/// An exception of class `kind` of `clamber.errors` with `message`, its attributes set by `set`. Should the
/// class itself fail to load, that failure is raised instead.
fn exception(kind: &str, message: &str, set: impl FnOnce(&Bound<'_, PyAny>) -> PyResult<()>) -> PyErr {
    Python::attach(|py| {
        let make = || -> PyResult<PyErr> {
            let value = py.import("clamber.errors")?.getattr(kind)?.call1((message,))?;
            set(&value)?;
            Ok(PyErr::from_value(value))
        };
        make().unwrap_or_else(|e| e)
    })
}

/// An exception of class `kind` of `clamber.errors` with `message` and the attributes `attrs`.
pub fn raise(kind: &str, message: impl Into<String>, attrs: &[(&str, Option<String>)]) -> PyErr {
    exception(kind, &message.into(), |value| attrs.iter().try_for_each(|(name, v)| value.setattr(*name, v.clone())))
}

/// A problem, robot or terrain that cannot be read or is not valid.
pub fn model(e: ModelError) -> PyErr {
    let message = e.to_string();
    match e {
        ModelError::Io { path, error } if error.kind() == std::io::ErrorKind::NotFound => {
            raise("FileNotFound", message, &[("path", Some(path.display().to_string()))])
        }
        ModelError::Io { path, .. }
        | ModelError::Write { path, .. }
        | ModelError::Exists { path, .. }
        | ModelError::NotAFile { path, .. }
        | ModelError::TooLarge { path, .. } => {
            raise("FileError", message, &[("path", Some(path.display().to_string()))])
        }
        ModelError::Invalid { context, field, .. } => {
            raise("ProblemError", message, &[("field", Some(field)), ("where", Some(context))])
        }
        ModelError::Parse { path, .. } | ModelError::UnknownFormat { path } => {
            raise("ProblemError", message, &[("field", None), ("where", Some(path.display().to_string()))])
        }
    }
}

/// Planner settings out of range: the field, as the `settings` dict of `plan` names it.
pub fn settings(e: &SettingsError) -> PyErr {
    raise("SettingsError", format!("settings: {e}"), &[("field", Some(e.field.to_owned())), ("where", None)])
}

/// A run that could not start.
pub fn plan(e: PlanError) -> PyErr {
    match &e {
        PlanError::Settings(s) => settings(s),
        PlanError::Classifier(_) => raise("ClassifierError", e.to_string(), &[("field", Some("classifier".into()))]),
        _ => raise("ProblemError", e.to_string(), &[("field", Some("start".into())), ("where", None)]),
    }
}

/// A run that could not be set up: its classifier or its planner.
pub fn run(e: clamber::RunError) -> PyErr {
    match e {
        clamber::RunError::Classifier(c) => classifier(c),
        clamber::RunError::Plan(p) => plan(p),
    }
}

/// No classifier could be had.
pub fn classifier(e: clamber::classifier::ChoiceError) -> PyErr {
    match e {
        clamber::classifier::ChoiceError::Model(m) => model_file(m),
        e => raise("ClassifierError", e.to_string(), &[("field", Some("classifier".into()))]),
    }
}

/// A classifier file that cannot be read or used.
pub fn model_file(e: ModelFileError) -> PyErr {
    match e {
        ModelFileError::File(m @ (ModelError::Io { .. } | ModelError::NotAFile { .. } | ModelError::Write { .. })) => {
            model(m)
        }
        e => raise("ClassifierError", e.to_string(), &[("field", Some("classifier".into()))]),
    }
}

/// A plan file that cannot be read.
pub fn plan_file(e: PlanFileError) -> PyErr {
    match e {
        PlanFileError::File(m @ (ModelError::Io { .. } | ModelError::NotAFile { .. } | ModelError::Write { .. })) => {
            model(m)
        }
        e => raise("PlanFileError", e.to_string(), &[("field", None), ("where", None)]),
    }
}

/// A step of the learning pipeline that could not be done.
pub fn pipeline(e: PipelineError) -> PyErr {
    match e {
        PipelineError::Robot(m) => model(m),
        PipelineError::Options(m) => {
            let (message, field) = python_names(&m);
            raise("InputError", message, &[("field", field), ("where", None)])
        }
        e => raise("LabelsError", e.to_string(), &[("field", None), ("where", None)]),
    }
}

/// A bad argument of a binding function: the argument's name and why.
pub fn argument(name: &str, why: impl std::fmt::Display) -> PyErr {
    raise("InputError", format!("{name}: {why}"), &[("field", Some(name.to_owned())), ("where", None)])
}

/// The pipeline's messages name options by their command-line flags (`--count`); Python names them as
/// keyword arguments (`count`). The message with every flag renamed, and the first flag's name.
fn python_names(message: &str) -> (String, Option<String>) {
    let mut first = None;
    let words: Vec<String> = message
        .split(' ')
        .map(|w| match w.strip_prefix("--") {
            Some(flag) if flag.starts_with(|c: char| c.is_ascii_lowercase()) => {
                let name = flag.replace('-', "_");
                let bare: String = name.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
                first.get_or_insert(bare);
                name
            }
            _ => w.to_owned(),
        })
        .collect();
    (words.join(" "), first)
}

/// An exception of class `kind` with `message` and one attribute holding a Python object.
pub fn raise_with(kind: &str, message: &str, name: &str, value: Py<PyAny>) -> PyErr {
    exception(kind, message, |exc| exc.setattr(name, value))
}

/// An invalid plan: the broken rule in a word and the motion where it breaks.
pub fn violation(v: &clamber::verify::Violation) -> PyErr {
    exception("VerificationError", &v.to_string(), |exc| {
        exc.setattr("rule", v.kind())?;
        exc.setattr("motion", v.motion())
    })
}
