//! File-level key/value metadata of every table (docs/tables.md §3): what is needed to rebuild
//! and interpret the rows years later — the ensemble file, the thresholds, the program and the
//! random-number stack that drew the masses.

use std::collections::BTreeMap;

use parquet::file::metadata::KeyValue;
use sha2::{Digest, Sha256};
use sphmc_solver::heterogeneity::RNG_VERSIONS;

/// sphmc's version (the crate version).
pub const KEY_VERSION: &str = "sphmc.version";
/// The git revision of the build, as the caller obtained it.
pub const KEY_GIT_REVISION: &str = "sphmc.git_revision";
/// The ensemble file, as JSON.
pub const KEY_ENSEMBLE: &str = "sphmc.ensemble";
/// SHA-256 of the UTF-8 bytes of the `sphmc.ensemble` value, 64 lower-case hex digits.
pub const KEY_ENSEMBLE_SHA256: &str = "sphmc.ensemble_sha256";
/// The metric thresholds, as JSON.
pub const KEY_THRESHOLDS: &str = "sphmc.thresholds";
/// The random-number stack (`RNG_VERSIONS`), as JSON.
pub const KEY_RNG: &str = "sphmc.rng";

/// The keys every table has, in the order they are written.
pub const REQUIRED_KEYS: [&str; 6] = [
    KEY_VERSION,
    KEY_GIT_REVISION,
    KEY_ENSEMBLE,
    KEY_ENSEMBLE_SHA256,
    KEY_THRESHOLDS,
    KEY_RNG,
];

/// The key under which arrow-rs stores the Arrow schema; written by the library, not by us.
const ARROW_SCHEMA_KEY: &str = "ARROW:schema";

/// The file-level metadata of a table. Build it with [`TableMetadata::new`], which fills in
/// the version, the ensemble's digest and the random-number stack of this build; a table read
/// back returns what its file holds (which may come from another build).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TableMetadata {
    /// `sphmc.version`.
    pub version: String,
    /// `sphmc.git_revision`.
    pub git_revision: String,
    /// `sphmc.ensemble`: the ensemble file as JSON.
    pub ensemble: String,
    /// `sphmc.ensemble_sha256`: SHA-256 of `ensemble`'s bytes, lower-case hex.
    pub ensemble_sha256: String,
    /// `sphmc.thresholds`: the metric thresholds as JSON.
    pub thresholds: String,
    /// `sphmc.rng`: generator, seeding, mass algorithm and the rand, rand_pcg and rand_distr
    /// versions, as JSON.
    pub rng: String,
    /// Any further entries (e.g. the shard of a cluster array); keys must differ from the
    /// `sphmc.*` keys above and from `ARROW:schema`.
    pub extra: BTreeMap<String, String>,
}

impl TableMetadata {
    /// Metadata of this build: `git_revision` as the caller obtained it (e.g. `git describe
    /// --always --dirty`, or "unknown"), the ensemble file and the thresholds as JSON.
    pub fn new(
        git_revision: impl Into<String>,
        ensemble_json: impl Into<String>,
        thresholds_json: impl Into<String>,
    ) -> TableMetadata {
        let ensemble = ensemble_json.into();
        TableMetadata {
            version: env!("CARGO_PKG_VERSION").to_string(),
            git_revision: git_revision.into(),
            ensemble_sha256: sha256_hex(ensemble.as_bytes()),
            ensemble,
            thresholds: thresholds_json.into(),
            rng: rng_json(),
            extra: BTreeMap::new(),
        }
    }

    /// The same with one more free entry.
    pub fn with_extra(mut self, key: impl Into<String>, value: impl Into<String>) -> Self {
        self.extra.insert(key.into(), value.into());
        self
    }

    /// The entries to write, after checking that the JSON values parse, that the digest
    /// matches the ensemble and that no free key shadows a reserved one. An error is
    /// `(key, problem)`.
    pub(crate) fn to_key_values(&self) -> Result<Vec<KeyValue>, (String, String)> {
        self.check()?;
        for key in self.extra.keys() {
            if REQUIRED_KEYS.contains(&key.as_str()) || key == ARROW_SCHEMA_KEY {
                return Err((
                    key.clone(),
                    "is reserved and may not be an extra entry".to_string(),
                ));
            }
        }
        let fixed = REQUIRED_KEYS.iter().zip(self.required_values());
        Ok(fixed
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .chain(self.extra.iter().map(|(k, v)| (k.clone(), v.clone())))
            .map(|(k, v)| KeyValue::new(k, v))
            .collect())
    }

    /// The metadata of a file: every required key, everything else except the Arrow schema
    /// into `extra`. An error is `(key, problem)`.
    pub(crate) fn from_key_values(
        entries: Option<&Vec<KeyValue>>,
    ) -> Result<TableMetadata, (String, String)> {
        let mut all: BTreeMap<String, String> = BTreeMap::new();
        for kv in entries.into_iter().flatten() {
            let value = kv.value.clone().ok_or_else(|| {
                (
                    kv.key.clone(),
                    "has no value (every entry is a string)".to_string(),
                )
            })?;
            if all.insert(kv.key.clone(), value).is_some() {
                return Err((kv.key.clone(), "appears more than once".to_string()));
            }
        }
        all.remove(ARROW_SCHEMA_KEY);
        let mut take = |key: &str| {
            all.remove(key).ok_or_else(|| {
                (
                    key.to_string(),
                    "is missing: the file was not written by sphmc's table writer".to_string(),
                )
            })
        };
        let meta = TableMetadata {
            version: take(KEY_VERSION)?,
            git_revision: take(KEY_GIT_REVISION)?,
            ensemble: take(KEY_ENSEMBLE)?,
            ensemble_sha256: take(KEY_ENSEMBLE_SHA256)?,
            thresholds: take(KEY_THRESHOLDS)?,
            rng: take(KEY_RNG)?,
            extra: all,
        };
        meta.check()?;
        Ok(meta)
    }

    fn required_values(&self) -> [&str; 6] {
        [
            &self.version,
            &self.git_revision,
            &self.ensemble,
            &self.ensemble_sha256,
            &self.thresholds,
            &self.rng,
        ]
    }

    /// JSON values parse and the digest is the ensemble's.
    fn check(&self) -> Result<(), (String, String)> {
        for (key, value) in [
            (KEY_ENSEMBLE, &self.ensemble),
            (KEY_THRESHOLDS, &self.thresholds),
            (KEY_RNG, &self.rng),
        ] {
            if let Err(e) = serde_json::from_str::<serde_json::Value>(value) {
                return Err((key.to_string(), format!("is not valid JSON: {e}")));
            }
        }
        let digest = sha256_hex(self.ensemble.as_bytes());
        if self.ensemble_sha256 != digest {
            return Err((
                KEY_ENSEMBLE_SHA256.to_string(),
                format!(
                    "is {:?} but the SHA-256 of {KEY_ENSEMBLE} is {digest}",
                    self.ensemble_sha256
                ),
            ));
        }
        Ok(())
    }
}

/// The random-number stack of this build as JSON (`sphmc_solver::heterogeneity::RNG_VERSIONS`).
pub fn rng_json() -> String {
    serde_json::to_string(&RNG_VERSIONS).expect("a struct of strings serialises to JSON")
}

/// SHA-256 of `bytes` as 64 lower-case hex digits.
pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}
