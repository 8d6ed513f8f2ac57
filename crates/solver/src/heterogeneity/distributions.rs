//! Independent per-particle weight laws, each drawn by inversion from one 64-bit generator
//! output (two for none of them), with explicit `libm` transforms.
//!
//! Every weight law here has mean 1 (the weight is the particle mass relative to the mean
//! particle mass), except where the doc of a law says how its mean is removed by the final
//! normalisation `m_j = M w_j / Σ w_k`.
//!
//! Why inversion and why `libm`: one generator output per particle makes the stream layout
//! trivial (particle j uses output j), and `libm` is a pure-Rust port of musl's maths, so
//! the bits are the same on every platform and in every build, whatever features other
//! crates turn on (docs/heterogeneity.md §5 measured 4–6 % of rand_distr's
//! lognormal and Weibull draws changing by 1 ulp with `num-traits/std`).

use super::normal::{std_normal_cdf, std_normal_quantile};

/// 2^-53.
const TWO_POW_M53: f64 = 1.0 / 9_007_199_254_740_992.0;
/// 2^-52.
const TWO_POW_M52: f64 = 1.0 / 4_503_599_627_370_496.0;

/// u = ⌊x / 2^11⌋ · 2^-53, uniform on {0, 2^-53, …, 1 − 2^-53} ⊂ [0, 1): the top 53 bits of
/// the output. This is NumPy's `Generator.random()` conversion, so Python reproduces it.
pub fn unit_closed_open(x: u64) -> f64 {
    (x >> 11) as f64 * TWO_POW_M53
}

/// u = (⌊x / 2^12⌋ + ½) · 2^-52, uniform on the odd multiples of 2^-53 in (0, 1): never 0 or
/// 1, symmetric (1 − u is exactly representable and has the same law), so ln u and Φ⁻¹(u)
/// are always finite.
pub fn unit_open(x: u64) -> f64 {
    ((x >> 12) as f64 + 0.5) * TWO_POW_M52
}

/// Uniform weight on [low, high): `w = low + (high − low)·u`, u from [`unit_closed_open`]
/// (NumPy's `uniform(low, high)` formula). Mean (low + high)/2 = 1 by validation.
#[derive(Clone, Copy, Debug)]
pub struct UniformWeight {
    low: f64,
    span: f64,
}

impl UniformWeight {
    pub fn new(low: f64, high: f64) -> Self {
        UniformWeight {
            low,
            span: high - low,
        }
    }

    pub fn sample(&self, x: u64) -> f64 {
        self.low + self.span * unit_closed_open(x)
    }
}

/// Normal weight with mean 1 and standard deviation `sd`, truncated below at `floor`
/// (i.e. conditioned on w ≥ floor), drawn by exact inversion.
///
/// With α = (floor − 1)/sd and Z standard normal conditioned on Z > α, the upper-tail
/// probability Φ(−Z) is uniform on (0, Φ(−α)), so `Z = −Φ⁻¹(u·Φ(−α))` and `w = 1 + sd·Z`.
/// Working with the upper tail keeps full relative precision (no 1 − Φ cancellation).
/// The truncation raises the mean to `1 + sd·φ(α)/Φ(−α)`; the mass normalisation removes it.
#[derive(Clone, Copy, Debug)]
pub struct TruncatedNormalWeight {
    sd: f64,
    floor: f64,
    upper_tail: f64,
}

impl TruncatedNormalWeight {
    pub fn new(sd: f64, floor: f64) -> Self {
        let alpha = (floor - 1.0) / sd;
        TruncatedNormalWeight {
            sd,
            floor,
            upper_tail: std_normal_cdf(-alpha),
        }
    }

    pub fn sample(&self, x: u64) -> f64 {
        let z = -std_normal_quantile(unit_open(x) * self.upper_tail);
        // Rounding in Φ⁻¹ may land one ulp below the floor; the law is continuous there.
        (1.0 + self.sd * z).max(self.floor)
    }
}

/// Lognormal weight with mean 1 and standard deviation `sd` (so `sd` is the coefficient of
/// variation of the particle mass; it is *not* the σ of ln w):
/// `ln w ~ N(μ, σ²)` with `σ² = ln(1 + sd²)` and `μ = −σ²/2`, drawn as `w = exp(μ + σ·Φ⁻¹(u))`.
#[derive(Clone, Copy, Debug)]
pub struct LogNormalWeight {
    mu: f64,
    sigma: f64,
}

impl LogNormalWeight {
    pub fn new(sd: f64) -> Self {
        let (mu, sigma) = lognormal_log_params(sd);
        LogNormalWeight { mu, sigma }
    }

    pub fn sample(&self, x: u64) -> f64 {
        libm::exp(self.mu + self.sigma * std_normal_quantile(unit_open(x)))
    }
}

/// (μ, σ) of ln w for a lognormal w with mean 1 and standard deviation `sd`:
/// `σ² = ln(1 + sd²)`, `μ = −σ²/2` (moments of the lognormal: E w = exp(μ + σ²/2),
/// Var w = (exp σ² − 1)·exp(2μ + σ²)).
pub fn lognormal_log_params(sd: f64) -> (f64, f64) {
    let sigma2 = libm::log1p(sd * sd);
    (-0.5 * sigma2, libm::sqrt(sigma2))
}

/// Weibull weight with shape k and the scale λ = 1/Γ(1 + 1/k) that makes the mean 1
/// (E w = λ·Γ(1 + 1/k)). Inverse CDF of F(w) = 1 − exp(−(w/λ)^k):
/// `w = λ·(−ln u)^{1/k}`, u from [`unit_open`] (u and 1 − u have the same law).
#[derive(Clone, Copy, Debug)]
pub struct WeibullWeight {
    scale: f64,
    inv_shape: f64,
}

impl WeibullWeight {
    pub fn new(shape: f64) -> Self {
        WeibullWeight {
            scale: weibull_unit_mean_scale(shape),
            inv_shape: 1.0 / shape,
        }
    }

    pub fn sample(&self, x: u64) -> f64 {
        self.scale * libm::pow(-libm::log(unit_open(x)), self.inv_shape)
    }
}

/// λ = 1/Γ(1 + 1/k): the Weibull scale with mean 1.
pub fn weibull_unit_mean_scale(shape: f64) -> f64 {
    1.0 / libm::tgamma(1.0 + 1.0 / shape)
}

/// Poisson counts K with mean λ = `mean_count` (zero allowed: a pore), weight `w = K/λ`
/// (mean 1). Drawn by inversion on a precomputed table of the CDF: the smallest k with
/// u < F(k), u from [`unit_closed_open`], found by binary search.
///
/// The table covers k ∈ [max(0, ⌊λ − 40√λ − 40⌋), ⌈λ + 40√λ + 40⌉]; the probability outside
/// is below e^-700 (Chernoff bounds), i.e. zero in double precision. The pmf is evaluated
/// in logs, `ln p_k = k ln λ − λ − ln Γ(k + 1)` (libm's lgamma), and the table is normalised
/// by its own sum so that F ends at exactly 1.
#[derive(Clone, Debug)]
pub struct PoissonWeight {
    first_k: u64,
    cdf: Vec<f64>,
    inv_mean: f64,
}

impl PoissonWeight {
    pub fn new(mean_count: f64) -> Self {
        let lambda = mean_count;
        let spread = 40.0 * libm::sqrt(lambda) + 40.0;
        let first_k = libm::floor(lambda - spread).max(0.0) as u64;
        let last_k = libm::ceil(lambda + spread) as u64;
        let ln_lambda = libm::log(lambda);
        let pmf: Vec<f64> = (first_k..=last_k)
            .map(|k| {
                let kf = k as f64;
                libm::exp(kf * ln_lambda - lambda - libm::lgamma(kf + 1.0))
            })
            .collect();
        let total: f64 = pmf.iter().sum();
        let mut acc = 0.0;
        let mut cdf: Vec<f64> = pmf
            .iter()
            .map(|p| {
                acc += p;
                acc / total
            })
            .collect();
        if let Some(last) = cdf.last_mut() {
            *last = 1.0;
        }
        PoissonWeight {
            first_k,
            cdf,
            inv_mean: 1.0 / lambda,
        }
    }

    /// The count K for one generator output.
    pub fn count(&self, x: u64) -> u64 {
        let u = unit_closed_open(x);
        // First index with u < F(k): the table is non-decreasing and ends at 1 > u.
        let i = self.cdf.partition_point(|&f| f <= u);
        self.first_k + i as u64
    }

    pub fn sample(&self, x: u64) -> f64 {
        self.count(x) as f64 * self.inv_mean
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_conversions_stay_in_range() {
        assert_eq!(unit_closed_open(0), 0.0);
        assert_eq!(unit_closed_open(u64::MAX), 1.0 - TWO_POW_M53);
        assert_eq!(unit_open(0), TWO_POW_M53);
        assert_eq!(unit_open(u64::MAX), 1.0 - TWO_POW_M53);
        // Symmetry: 1 − u is exactly the value for the complemented output.
        let x = 0x1234_5678_9abc_def0u64;
        assert_eq!(1.0 - unit_open(x), unit_open(!x));
    }

    #[test]
    fn uniform_bounds() {
        let u = UniformWeight::new(0.0, 2.0);
        assert_eq!(u.sample(0), 0.0);
        assert!(u.sample(u64::MAX) < 2.0);
    }

    #[test]
    fn truncated_normal_never_below_floor() {
        let t = TruncatedNormalWeight::new(0.5, 0.1);
        // The extreme outputs map to the two ends of the truncated range.
        assert!(t.sample(u64::MAX) >= 0.1);
        assert!((t.sample(u64::MAX) - 0.1).abs() < 1e-12);
        assert!(t.sample(0) > 1.0 + 0.5 * 8.0);
    }

    #[test]
    fn lognormal_parameters_give_unit_mean_and_requested_sd() {
        let sd = 0.7;
        let (mu, sigma) = lognormal_log_params(sd);
        let mean = libm::exp(mu + 0.5 * sigma * sigma);
        let var = libm::expm1(sigma * sigma) * libm::exp(2.0 * mu + sigma * sigma);
        assert!((mean - 1.0).abs() < 1e-15);
        assert!((var.sqrt() - sd).abs() < 1e-15);
    }

    #[test]
    fn weibull_scale_known_values() {
        // k = 1: exponential, Γ(2) = 1; k = 2: Γ(1.5) = √π/2.
        assert!((weibull_unit_mean_scale(1.0) - 1.0).abs() < 1e-15);
        let expected = 2.0 / std::f64::consts::PI.sqrt();
        assert!((weibull_unit_mean_scale(2.0) - expected).abs() < 1e-15);
    }

    #[test]
    fn poisson_table_small_and_large_means() {
        let p = PoissonWeight::new(2.0);
        assert_eq!(p.first_k, 0);
        // F(0) = e^-2, F(1) = 3e^-2 (pmf of Poisson(2)).
        assert!((p.cdf[0] - (-2.0f64).exp()).abs() < 1e-15);
        assert!((p.cdf[1] - 3.0 * (-2.0f64).exp()).abs() < 1e-15);
        assert_eq!(p.count(0), 0);
        let big = PoissonWeight::new(1.0e6);
        assert!(big.first_k > 900_000);
        let mid = big.count(1 << 63); // u = 1/2: the median of Poisson(1e6) is 1e6 (− 1/3 …)
        assert!((999_999..=1_000_000).contains(&mid), "{mid}");
    }
}
