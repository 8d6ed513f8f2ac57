//! Numerical guards: a run that goes wrong stops with an error value that names the step, the
//! particle and the reason — never a panic, never a silently wrong result.

use crate::particles::Particles;
use crate::tensor::Vec3;
use rayon::prelude::*;
use std::fmt;

/// What went wrong with one particle.
#[derive(Clone, Debug, PartialEq)]
pub enum Instability {
    /// A quantity became NaN or infinite.
    NonFinite(&'static str),
    /// Density became zero or negative.
    NonPositiveDensity(f64),
    /// Smoothing length outside its bounds (only reachable through a non-finite value, as h is
    /// clamped).
    SmoothingLength(f64),
    /// The particle left the domain (bounding box of the body padded by `solver.domain_padding`).
    LeftDomain(Vec3),
    /// The time step became non-finite or non-positive.
    TimeStep(f64),
    /// More steps than `solver.max_steps`.
    TooManySteps(u64),
    /// The material model panicked.
    MaterialPanic(String),
}

impl fmt::Display for Instability {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Instability::NonFinite(q) => write!(f, "{q} is not finite"),
            Instability::NonPositiveDensity(r) => write!(f, "density fell to {r} kg/m3"),
            Instability::SmoothingLength(h) => {
                write!(f, "smoothing length {h} m is outside its bounds")
            }
            Instability::LeftDomain(x) => write!(
                f,
                "left the domain at ({:.4}, {:.4}, {:.4}) m",
                x.x, x.y, x.z
            ),
            Instability::TimeStep(dt) => write!(f, "time step became {dt} s"),
            Instability::TooManySteps(n) => write!(f, "exceeded solver.max_steps = {n}"),
            Instability::MaterialPanic(m) => write!(f, "material update panicked: {m}"),
        }
    }
}

/// A run stopped because it went numerically wrong.
#[derive(Clone, Debug, PartialEq)]
pub struct SimError {
    pub step: u64,
    /// Simulated time, s.
    pub time: f64,
    /// Particle in creation order (None for whole-run failures).
    pub particle: Option<u32>,
    pub reason: Instability,
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.particle {
            Some(p) => write!(
                f,
                "unstable at step {} (t = {:.6e} s): particle {p} {}",
                self.step, self.time, self.reason
            ),
            None => write!(
                f,
                "unstable at step {} (t = {:.6e} s): {}",
                self.step, self.time, self.reason
            ),
        }
    }
}

impl std::error::Error for SimError {}

/// Axis-aligned box a particle must stay in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Domain {
    pub min: Vec3,
    pub max: Vec3,
}

impl Domain {
    #[inline]
    pub fn contains(&self, x: Vec3) -> bool {
        x.x >= self.min.x
            && x.x <= self.max.x
            && x.y >= self.min.y
            && x.y <= self.max.y
            && x.z >= self.min.z
            && x.z <= self.max.z
    }
}

/// The first particle (in working order, which is deterministic) whose state is invalid.
pub fn check_particles(
    p: &Particles,
    domain: &Domain,
    h_lo: f64,
    h_hi: f64,
) -> Option<(u32, Instability)> {
    (0..p.len()).into_par_iter().find_map_first(|i| {
        let bad = if !p.x[i].is_finite() {
            Some(Instability::NonFinite("position"))
        } else if !p.v[i].is_finite() {
            Some(Instability::NonFinite("velocity"))
        } else if !p.sigma[i].is_finite() {
            Some(Instability::NonFinite("stress"))
        } else if !p.e[i].is_finite() {
            Some(Instability::NonFinite("internal energy"))
        } else if !p.rho[i].is_finite() {
            Some(Instability::NonFinite("density"))
        } else if p.rho[i] <= 0.0 {
            Some(Instability::NonPositiveDensity(p.rho[i]))
        } else if !(p.h[i] >= h_lo && p.h[i] <= h_hi) {
            Some(Instability::SmoothingLength(p.h[i]))
        } else if !domain.contains(p.x[i]) {
            Some(Instability::LeftDomain(p.x[i]))
        } else {
            None
        };
        bad.map(|b| (p.id[i], b))
    })
}

/// The message of a caught panic (`catch_unwind`'s payload): the `String` or `&str` that
/// `panic!` was given, or "unknown panic".
pub fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<String>()
        .cloned()
        .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_else(|| "unknown panic".into())
}

/// A number for a message: plain when it is short (`0.25`, `1264`), scientific when plain
/// would be long (`1e308`, `6.4e19`, `5e-324`), so that no message line runs to hundreds of
/// digits.
pub fn short(v: f64) -> String {
    let plain = format!("{v}");
    if plain.len() <= 12 || !v.is_finite() {
        return plain;
    }
    let a = v.abs();
    if (1e-4..1e12).contains(&a) {
        // Six significant digits, trailing zeros dropped.
        let decimals = (5 - libm::floor(libm::log10(a)) as i32).max(0) as usize;
        let s = format!("{v:.decimals$}");
        let s = if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        };
        return s;
    }
    let sci = format!("{v:e}");
    match sci.split_once('e') {
        Some((m, e)) if m.len() > 8 => {
            let m: f64 = m.parse().unwrap_or(f64::NAN);
            format!("{}e{e}", (m * 1e5).round() / 1e5)
        }
        _ => sci,
    }
}

#[cfg(test)]
mod tests {
    use super::short;

    #[test]
    fn numbers_for_messages_are_short() {
        assert_eq!(short(0.25), "0.25");
        assert_eq!(short(1264.0), "1264");
        assert_eq!(short(1e308), "1e308");
        assert_eq!(short(5e-324), "5e-324");
        assert_eq!(short(3617.2700000000004), "3617.27");
        assert_eq!(short(21474836.48), "21474836.48");
        assert_eq!(short(7.378697629483821e19), "7.3787e19");
        assert_eq!(short(f64::INFINITY), "inf");
    }
}
