//! The `[material]` table and the one place that dispatches on the material model.
//!
//! A material is one variant of [`MaterialInput`] (what the file says) and of
//! [`MaterialModel`] (what the solver gets), with its own solver module. Everything that
//! needs the concrete material type — running a specimen, timing it for `sphmc check` — goes
//! through [`MaterialModel::apply`] with a [`UseMaterial`]; everything that only describes it
//! (`check`, the report's set-up table) reads [`MaterialModel::parameters`]. Adding a model is
//! a variant in each enum and an arm in each `match` below, and nothing elsewhere.

use serde::{Deserialize, Serialize};
use sphmc_solver::material::cscm::{Cscm, CscmInput, ParamRow};
use sphmc_solver::material::{Elastic, Material};

use crate::ensemble::input_error::{ConfigError, from_value, positive};

/// Elastic material (`model = "elastic"`): density and either (bulk, shear) or (young, poisson).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ElasticInput {
    #[serde(default = "default_density")]
    pub density: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bulk: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shear: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub young: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub poisson: Option<f64>,
}

fn default_density() -> f64 {
    2400.0
}

impl ElasticInput {
    pub fn resolve(&self) -> Result<Elastic, ConfigError> {
        positive("material.density", self.density)?;
        let m = match (self.bulk, self.shear, self.young, self.poisson) {
            (Some(k), Some(g), None, None) => {
                positive("material.bulk", k)?;
                positive("material.shear", g)?;
                Elastic::from_bulk_shear(self.density, k, g)
            }
            (None, None, Some(e), Some(nu)) => {
                positive("material.young", e)?;
                if !(nu.is_finite() && nu > -1.0 && nu < 0.5) {
                    return Err(ConfigError(format!(
                        "material.poisson: must be in (-1, 0.5), got {nu}"
                    )));
                }
                Elastic::from_young_poisson(self.density, e, nu)
            }
            _ => {
                return Err(ConfigError(
                    "material: an elastic material needs either bulk and shear, or young and \
                     poisson (Pa)"
                        .to_string(),
                ));
            }
        };
        Ok(m)
    }
}

/// The material of a specimen, as the ensemble file gives it.
// One value per ensemble file: the CSCM input's size is not worth a box.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "model", rename_all = "lowercase")]
pub enum MaterialInput {
    Elastic(ElasticInput),
    Cscm(CscmInput),
}

/// The `model` names, in the order error messages list them.
const MODELS: &str = "\"elastic\", \"cscm\"";

impl MaterialInput {
    /// From the `[material]` table: `model = "elastic"` or `"cscm"` and that model's fields.
    pub(crate) fn from_table(mut t: toml::Table) -> Result<MaterialInput, ConfigError> {
        let model = match t.remove("model") {
            Some(toml::Value::String(s)) => s,
            Some(other) => {
                return Err(ConfigError(format!(
                    "material.model: must be a string ({MODELS}), got {other}"
                )));
            }
            None => return Err(ConfigError(format!("material.model: required ({MODELS})"))),
        };
        let value = toml::Value::Table(t);
        match model.as_str() {
            "elastic" => from_value(value, "material.").map(MaterialInput::Elastic),
            "cscm" => from_value(value, "material.").map(MaterialInput::Cscm),
            other => Err(ConfigError(format!(
                "material.model: unknown model \"{other}\"; allowed: {MODELS}"
            ))),
        }
    }

    pub fn density(&self) -> f64 {
        match self {
            MaterialInput::Elastic(e) => e.density,
            MaterialInput::Cscm(c) => c.density,
        }
    }

    /// The material for the solver; `dx` is the default regularisation length of models that
    /// soften (CSCM).
    pub fn resolve(&self, dx: f64) -> Result<MaterialModel, ConfigError> {
        match self {
            MaterialInput::Elastic(e) => e.resolve().map(MaterialModel::Elastic),
            MaterialInput::Cscm(c) => c
                .resolve(dx)
                .map(|m| MaterialModel::Cscm(Box::new(m)))
                .map_err(|e| ConfigError(format!("material.{e}"))),
        }
    }
}

/// A material ready for the solver.
#[derive(Clone, Debug)]
pub enum MaterialModel {
    Elastic(Elastic),
    Cscm(Box<Cscm>),
}

/// Work that needs the concrete material type (the solver is generic over it).
pub trait UseMaterial {
    type Output;
    fn with<M: Material>(self, material: M) -> Self::Output;
}

impl MaterialModel {
    /// Run `work` with the concrete material.
    pub fn apply<W: UseMaterial>(self, work: W) -> W::Output {
        match self {
            MaterialModel::Elastic(m) => work.with(m),
            MaterialModel::Cscm(m) => work.with(*m),
        }
    }

    /// The model's name for people.
    pub fn name(&self) -> &'static str {
        match self {
            MaterialModel::Elastic(_) => "linear elastic",
            MaterialModel::Cscm(_) => "CSCM (LS-DYNA *MAT_159)",
        }
    }

    /// Reference density, kg/m³.
    pub fn density(&self) -> f64 {
        match self {
            MaterialModel::Elastic(m) => m.rho0,
            MaterialModel::Cscm(m) => m.density(),
        }
    }

    /// Longitudinal wave speed at the reference density, m/s (the time step's sound speed).
    pub fn wave_speed(&self) -> f64 {
        match self {
            MaterialModel::Elastic(m) => m.wave_speed(m.rho0),
            MaterialModel::Cscm(m) => m.wave_speed(m.density()),
        }
    }

    /// Every resolved parameter (SI) with its unit and source. The names are shared where
    /// the quantity is: `density`, `k`, `g`, `young`, `poisson` for every model.
    pub fn parameters(&self) -> Vec<ParamRow> {
        match self {
            MaterialModel::Elastic(m) => {
                let row = |name, value, unit| ParamRow {
                    name,
                    value,
                    unit,
                    source: "ensemble file".to_string(),
                };
                vec![
                    row("density", m.rho0, "kg/m3"),
                    row("k", m.bulk, "Pa"),
                    row("g", m.shear, "Pa"),
                    row("young", m.young(), "Pa"),
                    row("poisson", m.poisson(), "-"),
                ]
            }
            MaterialModel::Cscm(m) => m.rows(),
        }
    }

    /// One parameter by name.
    pub fn parameter(&self, name: &str) -> Option<f64> {
        self.parameters()
            .into_iter()
            .find(|r| r.name == name)
            .map(|r| r.value)
    }

    /// What `sphmc check` prints about the material: a headline and one line per
    /// parameter where the model has a table of them.
    pub fn describe(&self) -> String {
        match self {
            MaterialModel::Elastic(el) => format!(
                "material          elastic: rho {} kg/m3, K {:.4e} Pa, G {:.4e} Pa (E {:.4e} Pa, nu {:.4})\n",
                el.rho0,
                el.bulk,
                el.shear,
                el.young(),
                el.poisson()
            ),
            MaterialModel::Cscm(c) => {
                let mut s = String::from(
                    "material          CSCM (LS-DYNA MAT_159), parameters resolved in SI:\n",
                );
                for r in c.rows() {
                    s.push_str(&format!(
                        "  {:<8} {:>14.6e} {:<8} {}\n",
                        r.name, r.value, r.unit, r.source
                    ));
                }
                s
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_models_describe_themselves_by_shared_names() {
        let el = ElasticInput {
            density: 2400.0,
            bulk: Some(14.15e9),
            shear: Some(12.92e9),
            young: None,
            poisson: None,
        };
        let el = MaterialInput::Elastic(el).resolve(0.005).unwrap();
        let cscm = MaterialInput::Cscm(CscmInput::paper())
            .resolve(0.0025)
            .unwrap();
        for m in [&el, &cscm] {
            for name in ["density", "k", "g", "young", "poisson"] {
                assert!(
                    m.parameter(name).is_some_and(f64::is_finite),
                    "{} {name}",
                    m.name()
                );
            }
            assert_eq!(m.parameter("density"), Some(2400.0));
            assert!(
                m.wave_speed() > 3000.0 && m.wave_speed() < 4000.0,
                "{}",
                m.wave_speed()
            );
        }
        // Table 1 of the paper: K = 14.15 GPa for both.
        assert!((el.parameter("k").unwrap() - 14.15e9).abs() < 1.0);
        assert!(cscm.describe().contains("CSCM"));
        assert!(
            el.describe()
                .starts_with("material          elastic: rho 2400 kg/m3")
        );
    }

    /// `apply` hands the concrete type over.
    #[test]
    fn apply_dispatches_to_the_concrete_material() {
        struct Name;
        impl UseMaterial for Name {
            type Output = &'static str;
            fn with<M: Material>(self, _: M) -> &'static str {
                std::any::type_name::<M>()
            }
        }
        let cscm = MaterialInput::Cscm(CscmInput::paper())
            .resolve(0.0025)
            .unwrap();
        assert!(cscm.apply(Name).ends_with("Cscm"));
    }
}
