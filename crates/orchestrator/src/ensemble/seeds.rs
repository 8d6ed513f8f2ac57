//! Which specimens a run owns: the seed list (`--count`, `--seeds`, the file's default), its
//! shard of a cluster array (`--shard I/N`), and compact seed ranges for messages and the
//! output folder's manifest.
//!
//! Conventions (decided here, used by `run`, `slurm` and `merge`):
//! - `--seeds A..B` includes both ends (`--seeds 1..8` is eight specimens). `A..=B` is
//!   refused with a hint rather than accepted, so that there is one spelling, and a Rust
//!   reader's exclusive `A..B` habit meets a documented rule instead of a silent difference.
//!   Seeds are in 1..=2^53-1: 0 is the homogeneous baseline, and every reader (R's arrow reads
//!   Int64 as double) must hold a seed exactly.
//! - `--count N` is the seeds `first_seed ..= first_seed + N - 1` of the ensemble file.
//! - `--shard I/N` (0 <= I < N) keeps the seeds whose position in the sorted seed list is
//!   congruent to I modulo N: shards interleave, so that each holds a spread of seeds and
//!   shards of a list of S seeds differ in size by at most one. The homogeneous baseline
//!   belongs to shard 0 only. A shard may be empty (more shards than seeds).
//!
//! Every parse error is one line naming the option and what is allowed.

use crate::ensemble::specimen::SpecimenId;
use crate::tables::MAX_SEED;
use std::fmt;
use std::ops::RangeInclusive;

/// Most seeds one run may hold (a guard against `--seeds 1..9007199254740991`).
pub const MAX_SEEDS_PER_RUN: u64 = 1_000_000;

/// One shard of a cluster array: `index` of `count`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub index: u64,
    pub count: u64,
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl Shard {
    /// Does the shard own the seed at `position` of the sorted seed list?
    pub fn owns_position(&self, position: usize) -> bool {
        position as u64 % self.count == self.index
    }

    /// The homogeneous baseline runs in shard 0 only.
    pub fn owns_baseline(&self) -> bool {
        self.index == 0
    }
}

/// Parse `--shard I/N`.
pub fn parse_shard(text: &str) -> Result<Shard, String> {
    let bad = |why: &str| {
        format!("--shard: {why}; write I/N with 0 <= I < N, e.g. --shard 0/4, got {text:?}")
    };
    let (i, n) = text.split_once('/').ok_or_else(|| bad("no '/'"))?;
    let index = parse_digits(i).ok_or_else(|| bad("I is not a whole number"))?;
    let count = parse_digits(n).ok_or_else(|| bad("N is not a whole number"))?;
    if count == 0 {
        return Err(bad("N must be at least 1"));
    }
    if index >= count {
        return Err(bad("I must be less than N (indices start at 0)"));
    }
    Ok(Shard { index, count })
}

/// Parse `--seeds A..B` (both ends included).
pub fn parse_seeds(text: &str) -> Result<RangeInclusive<u64>, String> {
    let bad = |why: String| {
        format!(
            "--seeds: {why}; write A..B with 1 <= A <= B <= {MAX_SEED} (both ends included), got {text:?}"
        )
    };
    if text.contains("..=") {
        return Err(bad("A..=B is not accepted, A..B already includes B".into()));
    }
    let (a, b) = text.split_once("..").ok_or_else(|| bad("no '..'".into()))?;
    let a = parse_digits(a).ok_or_else(|| bad("A is not a whole number".into()))?;
    let b = parse_digits(b).ok_or_else(|| bad("B is not a whole number".into()))?;
    if a == 0 {
        return Err(bad(
            "seed 0 is the homogeneous baseline, which every run includes".into(),
        ));
    }
    if b > MAX_SEED {
        return Err(bad(format!(
            "B = {b} is above 2^53 - 1 (readers such as R hold seeds as doubles)"
        )));
    }
    if a > b {
        return Err(bad(format!("A = {a} is greater than B = {b}")));
    }
    Ok(a..=b)
}

/// `--count N`: the first N seeds of the ensemble file, from `first_seed`.
pub fn count_seeds(first_seed: u64, text: &str) -> Result<RangeInclusive<u64>, String> {
    let n = parse_digits(text).ok_or_else(|| {
        format!("--count: must be a whole number of specimens (at least 1), got {text:?}")
    })?;
    if n == 0 {
        return Err("--count: must be at least 1 (the baseline always runs besides)".into());
    }
    let last = first_seed
        .checked_add(n - 1)
        .filter(|&l| l <= MAX_SEED)
        .ok_or_else(|| {
            format!("--count: {n} specimens from first_seed = {first_seed} pass seed 2^53 - 1")
        })?;
    Ok(first_seed..=last)
}

/// A whole number of ASCII digits (no sign, no spaces), or None.
pub fn parse_digits(s: &str) -> Option<u64> {
    if s.is_empty() || !s.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    s.parse().ok()
}

/// The specimens a (possibly sharded) run owns: the baseline first (if this shard owns it),
/// then the seeds in ascending order. `seeds` must be sorted and free of duplicates.
pub fn owned_specimens(seeds: &[u64], shard: Option<Shard>) -> Vec<SpecimenId> {
    debug_assert!(seeds.windows(2).all(|w| w[0] < w[1]));
    let baseline = shard.is_none_or(|s| s.owns_baseline());
    baseline
        .then_some(SpecimenId::Homogeneous)
        .into_iter()
        .chain(
            seeds
                .iter()
                .enumerate()
                .filter(|(k, _)| shard.is_none_or(|s| s.owns_position(*k)))
                .map(|(_, &s)| SpecimenId::Heterogeneous(s)),
        )
        .collect()
}

/// Sorted seeds as inclusive ranges `(first, last)`, adjacent seeds joined.
pub fn to_ranges(seeds: impl IntoIterator<Item = u64>) -> Vec<(u64, u64)> {
    let mut v: Vec<u64> = seeds.into_iter().collect();
    v.sort_unstable();
    v.dedup();
    let mut out: Vec<(u64, u64)> = Vec::new();
    for s in v {
        match out.last_mut() {
            Some((_, last)) if *last + 1 == s => *last = s,
            _ => out.push((s, s)),
        }
    }
    out
}

/// Every seed of a list of inclusive ranges, ascending, without duplicates.
pub fn from_ranges(ranges: &[(u64, u64)]) -> Vec<u64> {
    let mut v: Vec<u64> = ranges.iter().flat_map(|&(a, b)| a..=b).collect();
    v.sort_unstable();
    v.dedup();
    v
}

/// Ranges as text: `1..8, 10, 12..13` ("none" when empty).
pub fn ranges_text(ranges: &[(u64, u64)]) -> String {
    if ranges.is_empty() {
        return "none".into();
    }
    ranges
        .iter()
        .map(|&(a, b)| {
            if a == b {
                a.to_string()
            } else {
                format!("{a}..{b}")
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_include_both_ends() {
        assert_eq!(parse_seeds("1..8").unwrap(), 1..=8);
        assert_eq!(parse_seeds("5..5").unwrap(), 5..=5);
        assert_eq!(
            parse_seeds(&format!("1..{MAX_SEED}")).unwrap(),
            1..=MAX_SEED
        );
    }

    #[test]
    fn bad_seeds_name_the_option() {
        for bad in [
            "",
            "8",
            "1..",
            "..8",
            "a..b",
            "1..=8",
            "-1..3",
            " 1..3",
            "0..3",
            "9..3",
            "1..9007199254740992",
            "1..99999999999999999999999",
        ] {
            let e = parse_seeds(bad).unwrap_err();
            assert!(e.starts_with("--seeds: "), "{bad}: {e}");
            assert!(!e.contains('\n'));
        }
        assert!(
            parse_seeds("9..3")
                .unwrap_err()
                .contains("A = 9 is greater than B = 3")
        );
    }

    #[test]
    fn shards() {
        assert_eq!(parse_shard("0/3").unwrap(), Shard { index: 0, count: 3 });
        assert_eq!(parse_shard("2/3").unwrap(), Shard { index: 2, count: 3 });
        for bad in [
            "3/3", "1/0", "1", "a/3", "1/3/4", "-1/3", "1 /3", "/3", "1/",
        ] {
            let e = parse_shard(bad).unwrap_err();
            assert!(e.starts_with("--shard: "), "{bad}: {e}");
        }
    }

    #[test]
    fn count() {
        assert_eq!(count_seeds(1, "8").unwrap(), 1..=8);
        assert_eq!(count_seeds(10, "1").unwrap(), 10..=10);
        assert!(count_seeds(1, "0").unwrap_err().starts_with("--count: "));
        assert!(count_seeds(1, "x").unwrap_err().starts_with("--count: "));
        assert!(
            count_seeds(MAX_SEED, "2")
                .unwrap_err()
                .starts_with("--count: ")
        );
    }

    /// The shards of a list partition it: every seed in exactly one shard, the baseline in
    /// shard 0, sizes within one of each other.
    #[test]
    fn shards_partition_the_seed_list() {
        let seeds: Vec<u64> = (3..=19).collect();
        for n in 1..=20u64 {
            let mut all = Vec::new();
            let mut sizes = Vec::new();
            for i in 0..n {
                let own = owned_specimens(&seeds, Some(Shard { index: i, count: n }));
                assert_eq!(own.contains(&SpecimenId::Homogeneous), i == 0);
                let het: Vec<u64> = own
                    .iter()
                    .filter_map(|s| match s {
                        SpecimenId::Heterogeneous(x) => Some(*x),
                        _ => None,
                    })
                    .collect();
                sizes.push(het.len());
                all.extend(het);
            }
            all.sort_unstable();
            assert_eq!(all, seeds, "N = {n}");
            assert!(sizes.iter().max().unwrap() - sizes.iter().min().unwrap() <= 1);
        }
        let whole = owned_specimens(&seeds, None);
        assert_eq!(whole.len(), seeds.len() + 1);
        assert_eq!(whole[0], SpecimenId::Homogeneous);
    }

    #[test]
    fn ranges_round_trip() {
        let r = to_ranges([5, 1, 2, 3, 9, 10, 3, 12]);
        assert_eq!(r, vec![(1, 3), (5, 5), (9, 10), (12, 12)]);
        assert_eq!(from_ranges(&r), vec![1, 2, 3, 5, 9, 10, 12]);
        assert_eq!(ranges_text(&r), "1..3, 5, 9..10, 12");
        assert_eq!(ranges_text(&[]), "none");
    }
}
