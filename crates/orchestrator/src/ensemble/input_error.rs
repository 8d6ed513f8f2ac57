//! The error of an ensemble file that cannot be used, and the small helpers every section's
//! validation shares: one line per problem, naming the field.

use std::fmt;

/// An ensemble file that cannot be used.
#[derive(Clone, Debug, PartialEq)]
pub struct ConfigError(pub String);

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ConfigError {}

pub(crate) fn err<T>(msg: impl Into<String>) -> Result<T, ConfigError> {
    Err(ConfigError(msg.into()))
}

/// TOML's errors span several lines (a source excerpt): keep them to one.
pub(crate) fn one_line(s: &str) -> String {
    let excerpt = |l: &str| {
        // Source excerpt lines look like "15 | cfl = 3", "|" or "^^^".
        let digits = l.chars().take_while(|c| c.is_ascii_digit()).count();
        l.starts_with('|')
            || l.chars().all(|c| c == '^' || c == ' ')
            || (digits > 0 && l[digits..].trim_start().starts_with('|'))
    };
    let mut parts: Vec<&str> = s
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !excerpt(l))
        .collect();
    parts.dedup();
    parts.join("; ")
}

pub(crate) fn positive(field: &str, v: f64) -> Result<(), ConfigError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        err(format!("{field}: must be a positive number, got {v}"))
    }
}
