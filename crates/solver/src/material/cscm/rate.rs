//! Viscoplastic rate effects of the CSCM (IRATE = 1), Duvaut–Lions form
//! (docs/cscm.md §5; \[R\] — the structure is the FHWA manual's, the details below are
//! our documented choices).
//!
//! * `σ_vp = (1 − γ) σ_T + γ σ_P`, `γ = (Δt/η) / (1 + Δt/η)`: σ_T the elastic trial from the
//!   previous viscoplastic stress, σ_P the inviscid return of the same step.
//! * Fluidity `η_c = η0c / ε̇^nc`, `η_t = η0t / ε̇^nt`, `η_s = SRATE·η_t`, interpolated with the
//!   pressure–shear transition of the fracture energies (PWRT / PWRC), from σ_P.
//! * ε̇ is the effective strain rate `√(⅔ Δε:Δε)/Δt` of the total strain increment (our
//!   choice; the manual's definition was not re-read, §9.2), floored at 1e-8 /s so that η
//!   stays finite when a point stops straining (it then relaxes with the fluidity of 1e-8 /s).
//! * Overstress limit: `‖σ_vp − σ_P‖ ≤ OVER` in the Frobenius norm (= |Δσ| for a uniaxial
//!   overstress), OVERC under compressive, OVERT under tensile pressure of σ_P; beyond it the
//!   overstress is scaled down onto the limit.
//! * The ETA0C / ETA0T fits are evaluated with f'c in psi (params.rs; §5.3 lists both
//!   readings: with psi the three polynomial terms are of comparable size, which is what a
//!   deliberate fit looks like, and Novozhilov's implementation uses psi since 2018).

use super::params::CscmParams;
use crate::tensor::Sym3;

/// Lowest effective strain rate used in the fluidity, 1/s.
pub const MIN_RATE: f64 = 1e-8;

/// Constants of the rate model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RateModel {
    pub eta0c: f64,
    pub nc: f64,
    pub eta0t: f64,
    pub nt: f64,
    pub srate: f64,
    pub overc: f64,
    pub overt: f64,
    pub pwrc: f64,
    pub pwrt: f64,
}

impl RateModel {
    /// The rate model of a parameter set.
    pub(crate) fn from_params(p: &CscmParams) -> RateModel {
        RateModel {
            eta0c: p.eta0c,
            nc: p.nc,
            eta0t: p.eta0t,
            nt: p.nt,
            srate: p.srate,
            overc: p.overc,
            overt: p.overt,
            pwrc: p.pwrc,
            pwrt: p.pwrt,
        }
    }
}

/// `√(⅔ Δε:Δε) / Δt`, floored at [`MIN_RATE`]; 0 for a non-positive or non-finite Δt.
#[inline]
pub fn effective_strain_rate(deps: &Sym3, dt: f64) -> f64 {
    if dt.is_nan() || dt <= 0.0 || !dt.is_finite() {
        return 0.0;
    }
    let r = (2.0 / 3.0 * deps.ddot(deps)).sqrt() / dt;
    if r.is_finite() {
        r.max(MIN_RATE)
    } else {
        MIN_RATE
    }
}

/// Viscous weight `γ = (Δt/η)/(1 + Δt/η)` (1 = inviscid, 0 = purely elastic trial).
#[inline]
pub fn gamma(dt: f64, eta: f64) -> f64 {
    if eta.is_nan() || eta <= 0.0 {
        return 1.0;
    }
    let x = dt / eta;
    if !x.is_finite() {
        return 1.0;
    }
    x / (1.0 + x)
}

impl RateModel {
    /// Fluidity η (s) at effective strain rate `rate` for the stress state (I1, J2) of σ_P.
    #[inline]
    pub fn fluidity(&self, rate: f64, i1: f64, j2: f64) -> f64 {
        let rate = rate.max(MIN_RATE);
        let eta_t = self.eta0t * rate.powf(-self.nt);
        let eta_s = self.srate * eta_t;
        let q = (3.0 * j2).sqrt();
        let (eta_end, ratio, pw) = if i1 < 0.0 {
            (eta_t, -i1, self.pwrt)
        } else {
            (self.eta0c * rate.powf(-self.nc), i1, self.pwrc)
        };
        let t = if q > 0.0 {
            (ratio / q).powf(pw).min(1.0)
        } else {
            1.0
        };
        eta_s + t * (eta_end - eta_s)
    }

    /// The viscoplastic stress from trial, inviscid stress and γ, with the overstress limit.
    #[inline]
    pub fn blend(&self, trial: &Sym3, inviscid: &Sym3, gamma: f64) -> Sym3 {
        let over = *trial - *inviscid;
        let mut extra = over.scale(1.0 - gamma);
        let limit = if -inviscid.trace() < 0.0 {
            self.overt
        } else {
            self.overc
        };
        let size = extra.norm();
        if size > limit && size.is_finite() {
            extra = extra.scale(limit / size);
        }
        *inviscid + extra
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_rate() -> (RateModel, f64) {
        let p = crate::material::cscm::params::build(
            &crate::material::cscm::params::CscmInput::paper(),
            0.0025,
        )
        .unwrap();
        (RateModel::from_params(&p), p.young())
    }

    #[test]
    fn one_dimensional_overstress_matches_t16() {
        // T16 (docs/cscm.md §7): in 1-D the Duvaut–Lions update at constant strain rate
        // reaches the steady overstress Δ = E·η·ε̇ = E·η0·ε̇^(1−n); at 1/s in compression that
        // is 4.64 MPa with the psi reading of ETA0C (9.39 MPa with the MPa reading).
        let (m, e) = paper_rate();
        let rate = 1.0;
        let eta = m.fluidity(rate, 40e6, (40e6f64).powi(2) / 3.0);
        assert!((eta / 1.5597e-4 - 1.0).abs() < 1e-3, "{eta}");
        let want = 4.64e6;
        assert!((e * eta * rate / want - 1.0).abs() < 2e-3);
        // Iterate the 1-D recursion σ ← (1−γ)(σ + EΔε) + γσ_P with σ_P fixed (perfectly
        // plastic) until steady; compare with E η ε̇.
        let dt = 1e-6;
        let g = gamma(dt, eta);
        let sp = 40e6;
        let mut s = sp;
        for _ in 0..200000 {
            s = (1.0 - g) * (s + e * rate * dt) + g * sp;
        }
        assert!(
            ((s - sp) / (e * eta * rate) - 1.0).abs() < 5e-3,
            "{}",
            s - sp
        );
        // The cap: at 1000 /s the estimate E η0 ε̇^(1−n) = 4.64·1000^0.22 = 20.5 MPa < 28.85, at
        // 1e4 /s it is 34.2 MPa, above OVERC, so the overstress is limited to 28.85 MPa.
        let inv = Sym3::diag(-40e6, 0.0, 0.0);
        let trial = Sym3::diag(-80e6, 0.0, 0.0);
        let b = m.blend(&trial, &inv, 0.0);
        assert!(((b - inv).norm() / 28.850e6 - 1.0).abs() < 1e-4);
        let b = m.blend(&trial, &inv, 0.9);
        assert!(((b - inv).norm() - 4e6).abs() < 1e-3);
    }

    #[test]
    fn rate_and_gamma_are_guarded() {
        assert_eq!(effective_strain_rate(&Sym3::diag(1e-3, 0.0, 0.0), 0.0), 0.0);
        assert_eq!(effective_strain_rate(&Sym3::ZERO, 1e-6), MIN_RATE);
        let r = effective_strain_rate(&Sym3::diag(1e-6, -1e-6, 0.0), 1e-6);
        assert!((r - (2.0f64 / 3.0 * 2.0).sqrt()).abs() < 1e-12);
        assert_eq!(gamma(1e-6, 0.0), 1.0);
        assert!((gamma(1.0, 1.0) - 0.5).abs() < 1e-15);
        assert!(gamma(1e-300, 1e300) >= 0.0);
    }
}
