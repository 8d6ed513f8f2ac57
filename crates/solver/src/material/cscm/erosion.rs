//! Erosion (LS-DYNA ERODE, docs/cscm.md §4.6 \[V\]).
//!
//! ERODE < 1: never. ERODE ≥ 1: a point erodes when its damage `max(d_b, d_d)` exceeds 0.99
//! and its maximum principal strain exceeds `ERODE − 1` (the keyword text prints "1.−ERODE";
//! ERODE − 1 is the only reading consistent with "ERODE = 1 gives strain-independent
//! erosion"). ERODE = 1 exactly: on damage alone. An eroded point returns zero stress for the
//! rest of the run and keeps its mass (the SPH solver keeps the particle in the mass sums).

/// Damage above which a point may erode.
pub const ERODE_DAMAGE: f64 = 0.99;

/// Whether a point with damage `damage` and maximum principal strain `eps1` erodes.
#[inline]
pub fn should_erode(erode: f64, damage: f64, eps1: f64) -> bool {
    if erode.is_nan() || erode < 1.0 || damage.is_nan() || damage <= ERODE_DAMAGE {
        return false;
    }
    let limit = erode - 1.0;
    limit <= 0.0 || eps1 > limit
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn erosion_rules_of_t15() {
        // ERODE = 1.05: damage > 0.99 and ε1 > 5 %.
        assert!(should_erode(1.05, 0.995, 0.051));
        assert!(!should_erode(1.05, 0.995, 0.049));
        assert!(!should_erode(1.05, 0.985, 0.2));
        // ERODE = 1: damage alone, whatever the strain.
        assert!(should_erode(1.0, 0.991, -0.01));
        assert!(!should_erode(1.0, 0.99, 1.0));
        // ERODE < 1: never.
        assert!(!should_erode(0.0, 1.0, 1.0));
        assert!(!should_erode(0.99, 1.0, 1.0));
        assert!(!should_erode(f64::NAN, 1.0, 1.0));
    }
}
