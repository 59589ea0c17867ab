//! Range checks of case values: each failure is one [`FlexaeroError`] naming the key, the
//! value and the valid range. Studies use the same checks for their `[study]` settings.

use crate::FlexaeroError;

/// `lo ≤ v ≤ hi`.
pub fn closed(lo: f64, hi: f64) -> impl Fn(f64) -> bool {
    move |v| v >= lo && v <= hi
}

/// `lo < v ≤ hi`.
pub fn open_closed(lo: f64, hi: f64) -> impl Fn(f64) -> bool {
    move |v| v > lo && v <= hi
}

/// `lo < v < hi`.
pub fn open(lo: f64, hi: f64) -> impl Fn(f64) -> bool {
    move |v| v > lo && v < hi
}

/// `value` must be finite and satisfy `ok`; else [`FlexaeroError::OutOfRange`] with `range`.
pub fn check(
    key: &str,
    value: f64,
    ok: impl Fn(f64) -> bool,
    range: &str,
) -> Result<(), FlexaeroError> {
    if value.is_finite() && ok(value) {
        Ok(())
    } else {
        Err(FlexaeroError::OutOfRange {
            key: key.to_string(),
            value,
            range: range.to_string(),
        })
    }
}

/// `value` must be finite.
pub fn check_finite(key: &str, value: f64) -> Result<(), FlexaeroError> {
    check(key, value, |_| true, "finite")
}

/// A list of 1 to 100 B-spline control points, each satisfying `ok`.
pub fn check_list(
    key: &str,
    values: &[f64],
    ok: impl Fn(f64) -> bool,
    range: &str,
) -> Result<(), FlexaeroError> {
    if values.is_empty() || values.len() > 100 {
        return Err(FlexaeroError::Invalid {
            key: key.to_string(),
            reason: format!("needs 1 to 100 control points, got {}", values.len()),
        });
    }
    for (k, &v) in values.iter().enumerate() {
        check(&format!("{key}[{k}]"), v, &ok, range)?;
    }
    Ok(())
}

/// A count in `[lo, hi]`.
pub fn check_count(key: &str, value: usize, lo: usize, hi: usize) -> Result<(), FlexaeroError> {
    if (lo..=hi).contains(&value) {
        Ok(())
    } else {
        Err(FlexaeroError::OutOfRange {
            key: key.to_string(),
            value: value as f64,
            range: format!("[{lo}, {hi}]"),
        })
    }
}

/// [`FlexaeroError::Invalid`] for `key`.
pub fn invalid(key: impl Into<String>, reason: impl Into<String>) -> FlexaeroError {
    FlexaeroError::Invalid {
        key: key.into(),
        reason: reason.into(),
    }
}
