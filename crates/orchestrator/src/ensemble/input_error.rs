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

/// Deserialize `value` (a table of the file, or the whole file) as `T`; an error names the
/// field by its path (`prefix` + the path inside `value`) and says in words what was expected
/// and what was given.
pub(crate) fn from_value<T: serde::de::DeserializeOwned>(
    value: toml::Value,
    prefix: &str,
) -> Result<T, ConfigError> {
    serde_path_to_error::deserialize(value).map_err(|e| {
        let path = e.path().to_string();
        // The TOML deserializer adds the key it failed in ("in `geometry.dx`"); the path
        // says that already.
        let raw = e.inner().to_string();
        let kept: Vec<&str> = raw
            .lines()
            .filter(|l| !l.trim_start().starts_with("in `"))
            .collect();
        let inner = one_line(&kept.join("\n"));
        let field = match (prefix, path.as_str()) {
            ("", ".") => String::new(),
            (p, ".") => p.trim_end_matches('.').to_string(),
            (p, path) => format!("{p}{path}"),
        };
        let (field, message) = match unknown_field(&inner) {
            // The path ends at the unknown key, or (for some formats) at its table.
            Some(key) if field == key || field.ends_with(&format!(".{key}")) => (field, inner),
            Some(key) if !field.is_empty() => (format!("{field}.{key}"), inner),
            Some(key) => (key, inner),
            None => (field, in_words(&inner)),
        };
        if field.is_empty() {
            ConfigError(message)
        } else {
            ConfigError(format!("{field}: {message}"))
        }
    })
}

/// The key of serde's "unknown field `zzz`, expected ..." message.
fn unknown_field(message: &str) -> Option<String> {
    let rest = message.strip_prefix("unknown field `")?;
    Some(rest.split('`').next()?.to_string())
}

/// serde's "invalid type: string \"abc\", expected f64" as "expected a number, got the string
/// \"abc\"" (and the same for the other types a file can hold).
fn in_words(message: &str) -> String {
    let Some(rest) = message.strip_prefix("invalid type: ") else {
        return message.to_string();
    };
    let Some((got, expected)) = rest.split_once(", expected ") else {
        return message.to_string();
    };
    let expected = match expected {
        "f64" => "a number",
        "u64" | "u32" | "usize" => "a whole number >= 0",
        "i64" => "a whole number",
        "a boolean" => "true or false",
        "a string" => "a string",
        other => other,
    };
    let got = if let Some(s) = got.strip_prefix("string ") {
        format!("the string {s}")
    } else if let Some(i) = got.strip_prefix("integer ") {
        format!("the whole number {}", i.trim_matches('`'))
    } else if let Some(f) = got.strip_prefix("floating point ") {
        format!("the number {}", f.trim_matches('`'))
    } else if let Some(b) = got.strip_prefix("boolean ") {
        format!("the boolean {}", b.trim_matches('`'))
    } else {
        got.to_string()
    };
    format!("expected {expected}, got {got}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Inner {
        #[allow(dead_code)]
        dx: f64,
    }

    #[derive(Debug, serde::Deserialize)]
    struct Outer {
        #[allow(dead_code)]
        geometry: Inner,
    }

    fn parse(text: &str) -> String {
        let v: toml::Table = toml::from_str(text).unwrap();
        from_value::<Outer>(toml::Value::Table(v), "")
            .unwrap_err()
            .0
    }

    #[test]
    fn errors_name_the_field_and_say_what_was_given() {
        assert_eq!(
            parse("[geometry]\ndx = \"abc\""),
            "geometry.dx: expected a number, got the string \"abc\""
        );
        assert_eq!(
            parse("[geometry]\ndx = true"),
            "geometry.dx: expected a number, got the boolean true"
        );
        let e = parse("[geometry]\ndx = 1.0\nzzz = 1");
        assert!(e.starts_with("geometry.zzz: unknown field `zzz`"), "{e}");
        let e = parse("[other]\n");
        assert!(e.contains("missing field `geometry`"), "{e}");
    }
}
