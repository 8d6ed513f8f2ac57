//! The standard normal distribution by explicit `libm` arithmetic: its CDF and its quantile.
//!
//! Normal deviates are drawn by inversion, `z = Φ⁻¹(u)`, one uniform per deviate, instead of
//! rand_distr's ziggurat: the number of generator outputs per particle is then fixed (one),
//! and every operation is either exactly rounded (+, −, ×, ÷, sqrt) or a pure-Rust `libm`
//! function, so the same seed gives the same bits on every platform and in every build
//! (rand_distr's float maths depends on whether some crate enables `num-traits/std`:
//! docs/heterogeneity.md §5).

/// Φ(x) = ½·erfc(−x/√2), the standard normal CDF; accurate to a few ulp in both tails
/// because erfc is used directly (no 1 − erf cancellation).
pub fn std_normal_cdf(x: f64) -> f64 {
    0.5 * libm::erfc(-x * std::f64::consts::FRAC_1_SQRT_2)
}

// AS 241 coefficients, highest degree first, with the digits as published (R's qnorm.c
// carries the same values).
#[allow(clippy::excessive_precision)]
const CENTRAL_NUM: [f64; 8] = [
    2509.0809287301226727,
    33430.575583588128105,
    67265.770927008700853,
    45921.953931549871457,
    13731.693765509461125,
    1971.5909503065514427,
    133.14166789178437745,
    3.387132872796366608,
];
#[allow(clippy::excessive_precision)]
const CENTRAL_DEN: [f64; 8] = [
    5226.495278852545925,
    28729.085735721942674,
    39307.89580009271061,
    21213.794301586595867,
    5394.1960214247511077,
    687.1870074920579083,
    42.313330701600911252,
    1.0,
];
#[allow(clippy::excessive_precision)]
const NEAR_TAIL_NUM: [f64; 8] = [
    7.7454501427834140764e-4,
    0.0227238449892691845833,
    0.24178072517745061177,
    1.27045825245236838258,
    3.64784832476320460504,
    5.7694972214606914055,
    4.6303378461565452959,
    1.42343711074968357734,
];
#[allow(clippy::excessive_precision)]
const NEAR_TAIL_DEN: [f64; 8] = [
    1.05075007164441684324e-9,
    5.475938084995344946e-4,
    0.0151986665636164571966,
    0.14810397642748007459,
    0.68976733498510000455,
    1.6763848301838038494,
    2.05319162663775882187,
    1.0,
];
#[allow(clippy::excessive_precision)]
const FAR_TAIL_NUM: [f64; 8] = [
    2.01033439929228813265e-7,
    2.71155556874348757815e-5,
    0.0012426609473880784386,
    0.026532189526576123093,
    0.29656057182850489123,
    1.7848265399172913358,
    5.4637849111641143699,
    6.6579046435011037772,
];
#[allow(clippy::excessive_precision)]
const FAR_TAIL_DEN: [f64; 8] = [
    2.04426310338993978564e-15,
    1.4215117583164458887e-7,
    1.8463183175100546818e-5,
    7.868691311456132591e-4,
    0.0148753612908506148525,
    0.13692988092273580531,
    0.59983220655588793769,
    1.0,
];

/// Horner's rule, coefficients from the highest degree down: ((c0·r + c1)·r + c2)·r + …
fn horner(r: f64, coeffs: &[f64]) -> f64 {
    coeffs[1..].iter().fold(coeffs[0], |acc, &c| acc * r + c)
}

/// Φ⁻¹(p) for p in (0, 1): Wichura's algorithm AS 241 (PPND16), rational approximations with
/// relative error about 1e-16 (M. J. Wichura, "The percentage points of the normal
/// distribution", Applied Statistics 37 (1988) 477–484). The central region |p − ½| ≤ 0.425
/// uses one rational function of 0.180625 − (p − ½)²; the tails a rational function of
/// r = √(−ln min(p, 1 − p)) (two pieces, split at r = 5).
///
/// Returns −∞ / +∞ at p = 0 / 1 and NaN outside [0, 1]; callers pass p in (0, 1).
pub fn std_normal_quantile(p: f64) -> f64 {
    if !(0.0..=1.0).contains(&p) {
        return f64::NAN;
    }
    if p == 0.0 {
        return f64::NEG_INFINITY;
    }
    if p == 1.0 {
        return f64::INFINITY;
    }
    let q = p - 0.5;
    if q.abs() <= 0.425 {
        let r = 0.180625 - q * q;
        return q * horner(r, &CENTRAL_NUM) / horner(r, &CENTRAL_DEN);
    }
    let tail = if q < 0.0 { p } else { 1.0 - p };
    let r = libm::sqrt(-libm::log(tail));
    let val = if r <= 5.0 {
        let r = r - 1.6;
        horner(r, &NEAR_TAIL_NUM) / horner(r, &NEAR_TAIL_DEN)
    } else {
        let r = r - 5.0;
        horner(r, &FAR_TAIL_NUM) / horner(r, &FAR_TAIL_DEN)
    };
    if q < 0.0 { -val } else { val }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// scipy 1.17.1 `scipy.special.ndtri(p)` (double precision reference).
    const NDTRI: [(f64, f64); 11] = [
        (1e-300, -37.0470962993612),
        (1e-20, -9.262340089798409),
        (1e-10, -6.361340902404056),
        (0.001, -3.090232306167813),
        (0.07, -1.4757910281791706),
        (0.3, -0.5244005127080409),
        (0.5, 0.0),
        (0.6, 0.2533471031357997),
        (0.975, 1.959963984540054),
        (0.999999, 4.753424308817087),
        (1.0 - 1.0 / 9007199254740992.0, 8.209536151601387),
    ];

    #[test]
    fn quantile_matches_scipy_ndtri() {
        for (p, z) in NDTRI {
            let got = std_normal_quantile(p);
            let tol = 4.0 * f64::EPSILON * z.abs().max(1e-300);
            assert!((got - z).abs() <= tol, "p={p}: got {got}, scipy {z}");
        }
    }

    /// Φ(Φ⁻¹(p)) = p over the whole range (round trip through an independent formula).
    #[test]
    fn quantile_inverts_cdf() {
        for i in 1..2000 {
            let p = i as f64 / 2000.0;
            let back = std_normal_cdf(std_normal_quantile(p));
            assert!((back - p).abs() <= 1e-15, "p={p}: Φ(Φ⁻¹(p)) = {back}");
        }
        // In the tail a relative error ε of z becomes a relative error ≈ z²·ε of Φ(z)
        // (d ln Φ/dz ≈ −z), so the round trip is allowed (1 + z²)·4e-16·few.
        for e in 1..300 {
            let p = 10f64.powi(-e);
            let z = std_normal_quantile(p);
            let back = std_normal_cdf(z);
            let tol = 2e-15 * (1.0 + z * z);
            assert!((back / p - 1.0).abs() < tol, "p={p:e}: {back:e}");
        }
    }

    #[test]
    fn cdf_known_values() {
        // Φ(1.959963984540054) = 0.975 and Φ(−1) = 0.15865525393145707 (scipy.special.ndtr).
        assert!((std_normal_cdf(1.959963984540054) - 0.975).abs() < 2e-16);
        assert!((std_normal_cdf(-1.0) - 0.15865525393145707).abs() < 1e-16);
    }

    #[test]
    fn out_of_range_is_nan_not_panic() {
        assert!(std_normal_quantile(-0.1).is_nan());
        assert!(std_normal_quantile(f64::NAN).is_nan());
        assert_eq!(std_normal_quantile(0.0), f64::NEG_INFINITY);
    }
}
