//! Average ranks with tie groups, in O(n log n).
//!
//! statrs' `mannwhitneyu` checks comparability with a loop over all pairs (O(n²)); this is
//! the sort-based ranking the rank tests here share (same result as scipy `rankdata(method=
//! "average")`).

use std::cmp::Ordering;

/// Ranks of finite values, 1-based, ties sharing the average of the positions they occupy.
/// Ranks are returned **doubled** (2·rank), which is always an integer, so rank sums can be
/// compared exactly. `tie_sizes` lists the size of every group of equal values (size ≥ 1),
/// in sorted order.
pub(crate) struct Ranks {
    pub doubled: Vec<u64>,
    pub tie_sizes: Vec<u64>,
}

impl Ranks {
    /// Σ(t³ − t) over tie groups, the tie correction of the rank statistics' variances.
    pub fn tie_term(&self) -> f64 {
        self.tie_sizes
            .iter()
            .map(|&t| {
                let t = t as f64;
                t * t * t - t
            })
            .sum()
    }

    pub fn has_ties(&self) -> bool {
        self.tie_sizes.iter().any(|&t| t > 1)
    }
}

/// Callers guarantee finite input (NaN would have no order).
pub(crate) fn average_ranks(values: &[f64]) -> Ranks {
    let n = values.len();
    let mut order: Vec<usize> = (0..n).collect();
    // Stable sort, and -0.0 == 0.0 as for every other comparison in this library.
    order.sort_by(|&a, &b| values[a].partial_cmp(&values[b]).unwrap_or(Ordering::Equal));
    let mut doubled = vec![0u64; n];
    let mut tie_sizes = Vec::new();
    let mut start = 0;
    while start < n {
        let mut end = start + 1;
        while end < n && values[order[end]] == values[order[start]] {
            end += 1;
        }
        // Positions start+1 ..= end share the rank (start + 1 + end) / 2.
        let r2 = (start + 1 + end) as u64;
        for &i in &order[start..end] {
            doubled[i] = r2;
        }
        tie_sizes.push((end - start) as u64);
        start = end;
    }
    Ranks { doubled, tie_sizes }
}
