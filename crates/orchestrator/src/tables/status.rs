//! The two enumerations of the result tables, `status` and `variant`: enums in the code,
//! lower-case strings only at the boundary (Parquet Utf8 columns, shard JSON). An unknown
//! string is an error naming the allowed values, never a silent default.

use serde::{Deserialize, Serialize};

/// How a specimen's run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// The run reached its end time.
    Ok,
    /// The run went numerically unstable (NaN, a particle left the domain, ...); the metrics
    /// describe the last valid state.
    Unstable,
    /// The run could not be done (set-up failed, or the solver panicked); metrics are null.
    Error,
}

/// Which kind of specimen a row is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Variant {
    /// The baseline: uniform masses, seed 0.
    Homogeneous,
    /// A seeded heterogeneous specimen, seed >= 1.
    Heterogeneous,
}

/// A closed set of names stored as a string column.
pub trait Named: Sized + Copy + 'static {
    /// Every value, in the order the allowed names are listed.
    const ALL: &'static [Self];
    /// What the column is called in messages.
    const WHAT: &'static str;
    fn as_str(&self) -> &'static str;

    /// The value of a name; the error lists the allowed names.
    fn parse(text: &str) -> Result<Self, String> {
        Self::ALL
            .iter()
            .copied()
            .find(|v| v.as_str() == text)
            .ok_or_else(|| {
                let allowed: Vec<String> = Self::ALL
                    .iter()
                    .map(|v| format!("{:?}", v.as_str()))
                    .collect();
                format!(
                    "unknown {} {text:?}; allowed: {}",
                    Self::WHAT,
                    allowed.join(", ")
                )
            })
    }
}

impl Named for Status {
    const ALL: &'static [Status] = &[Status::Ok, Status::Unstable, Status::Error];
    const WHAT: &'static str = "status";
    fn as_str(&self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Unstable => "unstable",
            Status::Error => "error",
        }
    }
}

impl Named for Variant {
    const ALL: &'static [Variant] = &[Variant::Homogeneous, Variant::Heterogeneous];
    const WHAT: &'static str = "variant";
    fn as_str(&self) -> &'static str {
        match self {
            Variant::Homogeneous => "homogeneous",
            Variant::Heterogeneous => "heterogeneous",
        }
    }
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::fmt::Display for Variant {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_unknown_names_are_errors() {
        for s in Status::ALL {
            assert_eq!(Status::parse(s.as_str()), Ok(*s));
            let json = serde_json::to_string(s).unwrap();
            assert_eq!(json, format!("{:?}", s.as_str()));
        }
        for v in Variant::ALL {
            assert_eq!(Variant::parse(v.as_str()), Ok(*v));
        }
        let e = Status::parse("OK").unwrap_err();
        assert_eq!(
            e,
            "unknown status \"OK\"; allowed: \"ok\", \"unstable\", \"error\""
        );
        assert!(serde_json::from_str::<Variant>("\"mixed\"").is_err());
    }
}
