//! What a gradient is taken with respect to.

use std::fmt;
use threepg_core::{Climate, Inputs, Real, Site, Species, Thinning, Var};

/// One differentiable input of a run (or of the objective).
///
/// Species, months and thinning events are 0-based indices. Integers of the inputs (dates,
/// settings, soil class) cannot be differentiated.
#[derive(Debug, Clone, PartialEq)]
pub enum Wrt {
    /// One of the 82 species parameters by r3PG name (`alphaCx`, `pFS20`, ...).
    Parameter {
        /// r3PG's parameter name.
        name: String,
        /// Species index (0-based).
        species: usize,
    },
    /// One of the 30 size-distribution coefficients by r3PG name (`Dscale0`, ...).
    SizeDist {
        /// r3PG's coefficient name.
        name: String,
        /// Species index (0-based).
        species: usize,
    },
    /// A site value: `latitude`, `altitude` (truncated by r3PG: zero derivative), `asw_i`,
    /// `asw_min`, `asw_max`.
    Site {
        /// Name of the site value.
        name: String,
    },
    /// An initial-state value of a species: `fertility`, `stems_n`, `biom_stem`, `biom_root`,
    /// `biom_foliage`; `asw_i` is accepted too (a site value, the species is ignored).
    Initial {
        /// Name of the initial-state value.
        name: String,
        /// Species index (0-based).
        species: usize,
    },
    /// A value of a thinning event: `age` (a threshold: zero derivative), `stems_n`, `stem`,
    /// `root`, `foliage`.
    Thinning {
        /// Species index (0-based).
        species: usize,
        /// Thinning event of the species (0-based, in age order).
        event: usize,
        /// Name of the field.
        field: String,
    },
    /// One month (row of the climate table, 0 = the initial-state month) of a climate series:
    /// `tmp_min`, `tmp_max`, `tmp_ave`, `prcp`, `srad`, `frost_days`, `vpd_day`, `co2`, `d13catm`.
    Climate {
        /// Name of the climate series.
        variable: String,
        /// Row of the climate table (0 = the initial-state month).
        month: usize,
    },
    /// The standard deviation of an observed variable in a log-likelihood objective.
    Sigma {
        /// The observed variable whose σ it is.
        variable: Var,
    },
}

impl Wrt {
    /// The species parameter `name` of `species`.
    pub fn parameter(name: &str, species: usize) -> Self {
        Wrt::Parameter { name: name.into(), species }
    }
    /// The initial-state value `name` of `species`.
    pub fn initial(name: &str, species: usize) -> Self {
        Wrt::Initial { name: name.into(), species }
    }
    /// The site value `name`.
    pub fn site(name: &str) -> Self {
        Wrt::Site { name: name.into() }
    }
    /// Climate series `variable` in row `month`.
    pub fn climate(variable: &str, month: usize) -> Self {
        Wrt::Climate { variable: variable.into(), month }
    }
    /// The σ of observed `variable`.
    pub fn sigma(variable: Var) -> Self {
        Wrt::Sigma { variable }
    }

    /// Parses a textual specification (for command lines), with species given by name or index:
    /// `parameter:NAME[:SPECIES]` (or just `NAME[:SPECIES]` of a parameter, species 0 if not
    /// given), `size_dist:NAME[:SPECIES]`,
    /// `site:NAME`, `initial:NAME[:SPECIES]`, `thinning:SPECIES:EVENT:FIELD`,
    /// `climate:VARIABLE:MONTH`, `sigma:VARIABLE`.
    pub fn parse<R: Real>(spec: &str, inputs: &Inputs<R>) -> Result<Self, String> {
        let parts: Vec<&str> = spec.split(':').collect();
        let species = |s: Option<&&str>| -> Result<usize, String> {
            match s {
                None => Ok(0),
                Some(s) => {
                    if let Some(i) = inputs.species.iter().position(|x| x.name == *s) {
                        Ok(i)
                    } else if let Ok(i) = s.parse::<usize>() {
                        Ok(i)
                    } else {
                        Err(format!("`{spec}`: unknown species `{s}`"))
                    }
                }
            }
        };
        let index = |s: &str| s.parse::<usize>().map_err(|_| format!("`{spec}`: `{s}` is not an index"));
        let w = match parts.as_slice() {
            ["parameter", name, rest @ ..] if rest.len() <= 1 => {
                Wrt::Parameter { name: name.to_string(), species: species(rest.first())? }
            }
            ["size_dist", name, rest @ ..] if rest.len() <= 1 => {
                Wrt::SizeDist { name: name.to_string(), species: species(rest.first())? }
            }
            ["site", name] => Wrt::Site { name: name.to_string() },
            ["initial", name, rest @ ..] if rest.len() <= 1 => {
                Wrt::Initial { name: name.to_string(), species: species(rest.first())? }
            }
            ["thinning", s, e, f] => {
                Wrt::Thinning { species: species(Some(s))?, event: index(e)?, field: f.to_string() }
            }
            ["climate", v, m] => Wrt::Climate { variable: v.to_string(), month: index(m)? },
            ["sigma", v] => Wrt::Sigma {
                variable: Var::from_name(v).ok_or_else(|| format!("`{spec}`: unknown output variable `{v}`"))?,
            },
            [name] => Wrt::Parameter { name: name.to_string(), species: 0 },
            [name, s] if !KEYWORDS.contains(name) => {
                Wrt::Parameter { name: name.to_string(), species: species(Some(s))? }
            }
            _ => return Err(format!("cannot read `{spec}` as a differentiable input")),
        };
        Ok(w)
    }
}

/// The first words of the textual specifications of [`Wrt::parse`] other than a bare parameter.
pub const KEYWORDS: [&str; 7] = ["parameter", "size_dist", "site", "initial", "thinning", "climate", "sigma"];

impl fmt::Display for Wrt {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Wrt::Parameter { name, species } => write!(f, "parameter:{name}:{species}"),
            Wrt::SizeDist { name, species } => write!(f, "size_dist:{name}:{species}"),
            Wrt::Site { name } => write!(f, "site:{name}"),
            Wrt::Initial { name, species } => write!(f, "initial:{name}:{species}"),
            Wrt::Thinning { species, event, field } => write!(f, "thinning:{species}:{event}:{field}"),
            Wrt::Climate { variable, month } => write!(f, "climate:{variable}:{month}"),
            Wrt::Sigma { variable } => write!(f, "sigma:{}", variable.name()),
        }
    }
}

/// The slot of the inputs (or of the objective's standard deviations `sigmas`, one per entry
/// of `sigma_vars`) that `wrt` names.
/// The input that `wrt` denotes in `inputs`, of any number type (a packed batch of lanes
/// included): every `Wrt` but an error sigma, which belongs to an objective
/// ([`crate::set`] sets those).
pub fn input_slot<'a, R: Real>(inputs: &'a mut Inputs<R>, wrt: &Wrt) -> Result<&'a mut R, String> {
    if let Wrt::Sigma { variable } = wrt {
        return Err(format!("{wrt}: the standard deviation of `{}` is the objective's, not an input", variable.name()));
    }
    slot(inputs, &mut [], &[], wrt)
}

pub(crate) fn slot<'a, R: Real>(
    inputs: &'a mut Inputs<R>,
    sigmas: &'a mut [R],
    sigma_vars: &[Var],
    wrt: &Wrt,
) -> Result<&'a mut R, String> {
    let n_sp = inputs.species.len();
    let sp = |s: usize| if s < n_sp { Ok(s) } else { Err(format!("{wrt}: there are {n_sp} species")) };
    match wrt {
        Wrt::Parameter { name, species } => {
            let s = sp(*species)?;
            inputs.species[s].parameters.get_mut(name).ok_or_else(|| format!("{wrt}: unknown parameter `{name}`"))
        }
        Wrt::SizeDist { name, species } => {
            let s = sp(*species)?;
            inputs.species[s]
                .size_dist
                .get_mut(name)
                .ok_or_else(|| format!("{wrt}: unknown size-distribution coefficient `{name}`"))
        }
        Wrt::Site { name } => inputs
            .site
            .number_mut(name)
            .ok_or_else(|| format!("{wrt}: unknown site value `{name}` ({})", Site::<R>::NUMBERS.join(", "))),
        Wrt::Initial { name, species } => {
            if name == "asw_i" {
                return Ok(&mut inputs.site.asw_i);
            }
            let s = sp(*species)?;
            inputs.species[s].number_mut(name).ok_or_else(|| {
                format!("{wrt}: unknown initial value `{name}` ({}, asw_i)", Species::<R>::INITIAL.join(", "))
            })
        }
        Wrt::Thinning { species, event, field } => {
            let s = sp(*species)?;
            let n_ev = inputs.species[s].thinning.len();
            let name = inputs.species[s].name.clone();
            let e = inputs.species[s].thinning.get_mut(*event).ok_or_else(|| {
                format!("thinning:{name}:{event}:{field}: {name} has {n_ev} thinning events, numbered from 0 in order of age")
            })?;
            e.number_mut(field).ok_or_else(|| {
                format!("{wrt}: unknown thinning field `{field}` ({})", Thinning::<R>::FIELDS.join(", "))
            })
        }
        Wrt::Climate { variable, month } => {
            let n = inputs.climate.len();
            let series = std::sync::Arc::make_mut(&mut inputs.climate).number_mut(variable).ok_or_else(|| {
                format!("{wrt}: unknown climate variable `{variable}` ({})", Climate::<R>::VARIABLES.join(", "))
            })?;
            series.get_mut(*month).ok_or_else(|| format!("{wrt}: the climate has {n} months"))
        }
        Wrt::Sigma { variable } => match sigma_vars.iter().position(|v| v == variable) {
            Some(i) => Ok(&mut sigmas[i]),
            None => Err(format!("{wrt}: the objective has no standard deviation for `{}`", variable.name())),
        },
    }
}
