//! The grid of a sweep: axes over dotted case keys (`flight.speed_m_s=20:40:5`,
//! `surface[0].span_m=12,15,18`) and the case of every point.
//!
//! A key is set by serialising the [`Case`] to a TOML value, replacing the value at the dotted
//! path and deserialising back (unknown keys are errors, as in a case file), so a sweep
//! accepts exactly what a case file accepts; the registry then checks every point's case and
//! study before anything runs.

use std::fmt::Write as _;

use crate::FlexaeroError;
use crate::case::Case;

/// Largest number of points of one sweep.
pub const MAX_POINTS: usize = 10_000;

/// One swept key and its values.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepAxis {
    /// Dotted case key, e.g. `flight.speed_m_s` or `surface[0].span_m`.
    pub key: String,
    /// The values, in order.
    pub values: Vec<toml::Value>,
}

fn invalid(key: &str, reason: impl Into<String>) -> FlexaeroError {
    FlexaeroError::Invalid {
        key: key.to_string(),
        reason: reason.into(),
    }
}

/// A TOML scalar from command-line text: a number, boolean or quoted string as TOML reads it,
/// otherwise the bare text as a string.
fn scalar_value(text: &str) -> toml::Value {
    let text = text.trim();
    toml::from_str::<toml::Table>(&format!("v = {text}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(text.to_string()))
}

impl SweepAxis {
    /// Parses `KEY=START:STOP:STEP` (inclusive: START, START + STEP, … up to STOP within
    /// 1e-9 STEP, each value computed as START + k·STEP) or `KEY=V1,V2,…`.
    pub fn parse(spec: &str) -> Result<Self, FlexaeroError> {
        let (key, values) = spec.split_once('=').ok_or_else(|| {
            invalid(
                "--set",
                format!("'{spec}' is not KEY=START:STOP:STEP or KEY=V1,V2,…"),
            )
        })?;
        let key = key.trim().to_string();
        if key.is_empty() {
            return Err(invalid("--set", format!("'{spec}' names no key")));
        }
        let values = values.trim();
        if values.is_empty() {
            return Err(invalid(&key, "no values given"));
        }
        let parts: Vec<&str> = values.split(':').collect();
        let values = if parts.len() == 3 {
            let number = |s: &str, what: &str| {
                s.trim()
                    .parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| {
                        invalid(
                            &key,
                            format!("{what} '{s}' of '{values}' is not a finite number"),
                        )
                    })
            };
            let (start, stop, step) = (
                number(parts[0], "start")?,
                number(parts[1], "stop")?,
                number(parts[2], "step")?,
            );
            if step == 0.0 || (stop - start) * step < 0.0 {
                return Err(FlexaeroError::OutOfRange {
                    key: format!("{key} step"),
                    value: step,
                    range: format!("non-zero, with the sign of stop − start = {}", stop - start),
                });
            }
            let n = ((stop - start) / step + 1e-9).floor() + 1.0;
            if n > MAX_POINTS as f64 {
                return Err(FlexaeroError::OutOfRange {
                    key: format!("{key} number of values"),
                    value: n,
                    range: format!("[1, {MAX_POINTS}]"),
                });
            }
            (0..n as usize)
                .map(|k| toml::Value::Float(start + k as f64 * step))
                .collect()
        } else if parts.len() == 1 {
            values.split(',').map(scalar_value).collect()
        } else {
            return Err(invalid(
                &key,
                format!("'{values}' is neither START:STOP:STEP nor a comma list"),
            ));
        };
        Ok(Self { key, values })
    }
}

/// One step of a dotted path.
#[derive(Debug, Clone, PartialEq)]
enum Step {
    Key(String),
    Index(usize),
}

fn parse_path(key: &str) -> Result<Vec<Step>, FlexaeroError> {
    let mut steps = Vec::new();
    for part in key.split('.') {
        let (name, mut rest) = match part.find('[') {
            Some(p) => (&part[..p], &part[p..]),
            None => (part, ""),
        };
        if name.is_empty() && rest.is_empty() {
            return Err(invalid(key, "empty path segment"));
        }
        if !name.is_empty() {
            match name.parse::<usize>() {
                Ok(i) => steps.push(Step::Index(i)),
                Err(_) => steps.push(Step::Key(name.to_string())),
            }
        }
        while !rest.is_empty() {
            let close = rest.find(']').ok_or_else(|| invalid(key, "unclosed '['"))?;
            let index = rest[1..close]
                .trim()
                .parse::<usize>()
                .map_err(|_| invalid(key, format!("'{}' is not an index", &rest[1..close])))?;
            steps.push(Step::Index(index));
            rest = &rest[close + 1..];
            if !rest.is_empty() && !rest.starts_with('[') {
                return Err(invalid(key, format!("unexpected '{rest}' after an index")));
            }
        }
    }
    Ok(steps)
}

/// The case with the value at the dotted `key` replaced by `value`, deserialised strictly (not
/// validated: the registry checks each point). An integer field takes a whole float
/// (`n_span_nodes=20:30:5`); a float field takes an integer.
pub fn set_case_value(case: &Case, key: &str, value: &toml::Value) -> Result<Case, FlexaeroError> {
    let steps = parse_path(key)?;
    let mut root = toml::Value::try_from(case)
        .map_err(|e| invalid(key, format!("case serialisation: {e}")))?;
    let (last, parents) = steps
        .split_last()
        .ok_or_else(|| invalid(key, "empty key"))?;
    let mut here = &mut root;
    let mut path = String::new();
    for step in parents {
        here = match (here, step) {
            (toml::Value::Table(t), Step::Key(k)) => {
                let _ = write!(path, "{}{k}", if path.is_empty() { "" } else { "." });
                t.get_mut(k)
                    .ok_or_else(|| invalid(key, format!("the case has no table '{path}'")))?
            }
            (toml::Value::Array(a), Step::Index(i)) => {
                let n = a.len();
                a.get_mut(*i).ok_or_else(|| {
                    invalid(
                        key,
                        format!("index {i} is out of range: '{path}' has {n} entries"),
                    )
                })?
            }
            (_, _) => return Err(invalid(key, format!("'{path}' cannot be indexed that way"))),
        };
    }
    let fit = |old: Option<&toml::Value>| -> toml::Value {
        match (old, value) {
            (Some(toml::Value::Integer(_)), toml::Value::Float(f))
                if f.fract() == 0.0 && f.abs() < 9.0e15 =>
            {
                toml::Value::Integer(*f as i64)
            }
            (Some(toml::Value::Float(_)), toml::Value::Integer(i)) => toml::Value::Float(*i as f64),
            _ => value.clone(),
        }
    };
    match (here, last) {
        (toml::Value::Table(t), Step::Key(k)) => {
            let new = fit(t.get(k));
            t.insert(k.clone(), new);
        }
        (toml::Value::Array(a), Step::Index(i)) => {
            let n = a.len();
            let slot = a.get_mut(*i).ok_or_else(|| {
                invalid(
                    key,
                    format!("index {i} is out of range: '{path}' has {n} entries"),
                )
            })?;
            *slot = fit(Some(slot));
        }
        _ => return Err(invalid(key, format!("'{path}' cannot be indexed that way"))),
    }
    root.try_into()
        .map_err(|e: toml::de::Error| invalid(key, e.message().trim().to_string()))
}

/// The values of every axis at grid point `index` (the last axis varies fastest).
pub fn point_values(axes: &[SweepAxis], index: usize) -> Vec<toml::Value> {
    let mut rest = index;
    let mut picks = vec![0; axes.len()];
    for (a, axis) in axes.iter().enumerate().rev() {
        picks[a] = rest % axis.values.len();
        rest /= axis.values.len();
    }
    axes.iter()
        .zip(&picks)
        .map(|(axis, &p)| axis.values[p].clone())
        .collect()
}

/// The number of points of the grid of `axes`, checked against [`MAX_POINTS`].
pub fn grid_size(axes: &[SweepAxis]) -> Result<usize, FlexaeroError> {
    if axes.is_empty() {
        return Err(invalid(
            "study.set",
            "a sweep needs at least one KEY=VALUES (--set on the command line)",
        ));
    }
    let n: f64 = axes.iter().map(|a| a.values.len() as f64).product();
    if n > MAX_POINTS as f64 {
        return Err(FlexaeroError::OutOfRange {
            key: "sweep points".into(),
            value: n,
            range: format!("[1, {MAX_POINTS}]"),
        });
    }
    Ok(n as usize)
}

/// `case` with every axis set to its value at grid point `index`.
pub fn point_case(case: &Case, axes: &[SweepAxis], index: usize) -> Result<Case, FlexaeroError> {
    let mut point = case.clone();
    for (axis, v) in axes.iter().zip(point_values(axes, index)) {
        point = set_case_value(&point, &axis.key, &v)?;
    }
    Ok(point)
}

/// The swept keys and values of a point, for messages: `key = value, …`.
pub fn describe_point(axes: &[SweepAxis], values: &[toml::Value]) -> String {
    axes.iter()
        .zip(values)
        .map(|(a, v)| format!("{} = {}", a.key, value_text(v)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// A swept value as text (numbers in shortest round-trip form, strings bare).
pub fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        toml::Value::Float(f) => format!("{f}"),
        other => other.to_string(),
    }
}
