//! A parameter space: named factors with bounds, priors and a transform to an unbounded space.
//!
//! Factors are named as `threepg-diff`'s `Wrt` names them (`alphaCx`, `alphaCx:SPECIES`,
//! `initial:biom_stem[:SPECIES]`, `site:asw_i`, `sigma:dbh` or the r3PG vignette's `err_dbh`,
//! `size_dist:NAME`, ...); the space itself does not interpret the names (the 3-PG objective,
//! [`crate::stand`], does). Values are in the units of the model input they name.
//!
//! The transform of a factor with bounds `[a, b]` is the logit of the box,
//! `z = ln((x − a)/(b − x))`, `x = a + (b − a) σ(z)` with `σ(z) = 1/(1 + e^(−z))`, whose
//! log-Jacobian is `ln|dx/dz| = ln(b − a) + ln σ(z) + ln(1 − σ(z))`.

use crate::error::{Origin, SpaceError};
use std::path::Path;

/// The prior density of a factor on its range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Prior {
    /// Uniform on `[lower, upper]`.
    Uniform,
    /// A normal `N(mean, sd²)` truncated to `[lower, upper]`.
    TruncatedNormal {
        /// Mean of the untruncated normal, in the factor's unit.
        mean: f64,
        /// Standard deviation of the untruncated normal, in the factor's unit.
        sd: f64,
    },
}

/// One free coordinate of the space.
#[derive(Debug, Clone, PartialEq)]
pub struct Factor {
    /// The name (a `Wrt` name for 3-PG).
    pub name: String,
    /// The starting or nominal value.
    pub default: f64,
    /// The lower bound (finite).
    pub lower: f64,
    /// The upper bound (finite, `> lower`).
    pub upper: f64,
    /// The prior on `[lower, upper]`.
    pub prior: Prior,
    /// Where the factor was defined, if from a table.
    pub origin: Option<Origin>,
}

/// A named value that is not a coordinate: a table row with an empty range.
#[derive(Debug, Clone, PartialEq)]
pub struct Fixed {
    /// The name.
    pub name: String,
    /// The value to set, or `None` (empty default) for "keep the model's own value".
    pub value: Option<f64>,
    /// Where it was defined.
    pub origin: Option<Origin>,
}

/// `ln √(2π)`.
const LN_SQRT_2PI: f64 = 0.918_938_533_204_672_8;

/// The logistic function, computed without overflow for either sign.
fn sigmoid(z: f64) -> f64 {
    if z >= 0.0 {
        1.0 / (1.0 + (-z).exp())
    } else {
        let e = z.exp();
        e / (1.0 + e)
    }
}

/// `ln(1 + eˣ)` without overflow.
fn softplus(x: f64) -> f64 {
    if x > 0.0 {
        x + (-x).exp().ln_1p()
    } else {
        x.exp().ln_1p()
    }
}

/// The standard normal distribution function `Φ(x)`.
fn normal_cdf(x: f64) -> f64 {
    0.5 * libm::erfc(-x / std::f64::consts::SQRT_2)
}

impl Factor {
    /// A factor with a uniform prior (no table origin).
    pub fn uniform(name: &str, default: f64, lower: f64, upper: f64) -> Self {
        Factor { name: name.to_string(), default, lower, upper, prior: Prior::Uniform, origin: None }
    }

    /// The natural value `x` of the unbounded coordinate `z`, with `dx/dz`.
    pub fn from_unbounded(&self, z: f64) -> (f64, f64) {
        let s = sigmoid(z);
        let w = self.upper - self.lower;
        ((self.lower + w * s).clamp(self.lower, self.upper), w * s * (1.0 - s))
    }

    /// The unbounded coordinate of `x` (±∞ at the bounds).
    pub fn to_unbounded(&self, x: f64) -> f64 {
        ((x - self.lower) / (self.upper - x)).ln()
    }

    /// `ln|dx/dz|` at `z`, and its derivative with respect to `z`.
    pub fn log_jacobian(&self, z: f64) -> (f64, f64) {
        let lj = (self.upper - self.lower).ln() - softplus(-z) - softplus(z);
        (lj, 1.0 - 2.0 * sigmoid(z))
    }

    /// The normalised log prior density at `x` and its derivative; `−∞` (derivative 0) outside
    /// the range.
    pub fn log_prior(&self, x: f64) -> (f64, f64) {
        if !(self.lower..=self.upper).contains(&x) {
            return (f64::NEG_INFINITY, 0.0);
        }
        match self.prior {
            Prior::Uniform => (-(self.upper - self.lower).ln(), 0.0),
            Prior::TruncatedNormal { mean, sd } => {
                let z = (x - mean) / sd;
                let mass = normal_cdf((self.upper - mean) / sd) - normal_cdf((self.lower - mean) / sd);
                (-(LN_SQRT_2PI + sd.ln() + 0.5 * z * z + mass.ln()), -z / sd)
            }
        }
    }
}

/// What reading a factor does when its default lies outside its range.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum OutsideDefault {
    /// An error ([`SpaceError::DefaultOutside`]), naming the file and row.
    #[default]
    Error,
    /// Accepted as written: methods that only sample the range (Morris, Sobol, DGSM) never use
    /// a factor's default. [`ParameterSpace::defaults_outside`] lists such factors. (The r3PG
    /// vignette's `param_solling.csv` has three: `SLA0`, `SLA1`, `k`.)
    Allow,
}

/// Factors (the coordinates, in order) and fixed values.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ParameterSpace {
    factors: Vec<Factor>,
    fixed: Vec<Fixed>,
}

fn split_line(line: &str) -> Vec<&str> {
    line.split(',').map(|f| f.trim().trim_matches('"')).collect()
}

impl ParameterSpace {
    /// A space of the given factors (checked as a table's rows are) and no fixed values.
    pub fn new(factors: Vec<Factor>) -> Result<Self, SpaceError> {
        let mut space = ParameterSpace::default();
        for f in factors {
            space.push_factor(f, OutsideDefault::Error)?;
        }
        Ok(space)
    }

    /// Reads a table `param_name,default,min,max[,mean,sd]` (the r3PG vignette's
    /// `param_solling.csv` and `error_solling.csv`): a row with `min` and `max` is a factor
    /// (uniform prior, or truncated normal where `mean` and `sd` are given), a row with both
    /// empty a fixed value (its default; an empty default keeps the model's value). `file`
    /// names the text in errors. A default outside its range is an error.
    pub fn from_csv(text: &str, file: &str) -> Result<Self, SpaceError> {
        Self::from_csv_with(text, file, OutsideDefault::Error)
    }

    /// [`ParameterSpace::from_csv`] with a choice of what a default outside its range is.
    pub fn from_csv_with(text: &str, file: &str, outside: OutsideDefault) -> Result<Self, SpaceError> {
        let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
        let header: Vec<&str> = lines.next().map(|(_, l)| split_line(l)).unwrap_or_default();
        let col = |name: &'static str| {
            header
                .iter()
                .position(|h| *h == name)
                .ok_or(SpaceError::MissingColumn { file: file.to_string(), column: name })
        };
        let (c_name, c_default, c_min, c_max) = (col("param_name")?, col("default")?, col("min")?, col("max")?);
        let (c_mean, c_sd) = (col("mean").ok(), col("sd").ok());
        let mut space = ParameterSpace::default();
        for (i, line) in lines {
            let at = Origin { file: file.to_string(), row: i + 1 };
            let cells = split_line(line);
            let cell = |c: Option<usize>| c.and_then(|c| cells.get(c).copied()).unwrap_or("");
            let number = |c: Option<usize>, column: &'static str| -> Result<Option<f64>, SpaceError> {
                let s = cell(c);
                if s.is_empty() || s == "NA" {
                    return Ok(None);
                }
                s.parse().map(Some).map_err(|_| SpaceError::NotANumber { at: at.clone(), column, text: s.to_string() })
            };
            let name = cell(Some(c_name)).to_string();
            let default = number(Some(c_default), "default")?;
            let (min, max) = (number(Some(c_min), "min")?, number(Some(c_max), "max")?);
            let (mean, sd) = (number(c_mean, "mean")?, number(c_sd, "sd")?);
            let incomplete = |column, what| SpaceError::Incomplete { at: at.clone(), column, name: name.clone(), what };
            match (min, max) {
                (None, None) => {
                    if mean.is_some() || sd.is_some() {
                        return Err(incomplete("min", "a range [min, max] for its prior"));
                    }
                    space.push_fixed(Fixed { name: name.clone(), value: default, origin: Some(at.clone()) })?;
                }
                (Some(lower), Some(upper)) => {
                    let prior = match (mean, sd) {
                        (None, None) => Prior::Uniform,
                        (Some(mean), Some(sd)) => Prior::TruncatedNormal { mean, sd },
                        (Some(_), None) => return Err(incomplete("sd", "an sd with its prior mean")),
                        (None, Some(_)) => return Err(incomplete("mean", "a mean with its prior sd")),
                    };
                    let default = default.ok_or_else(|| incomplete("default", "a default value within its range"))?;
                    space.push_factor(
                        Factor { name: name.clone(), default, lower, upper, prior, origin: Some(at.clone()) },
                        outside,
                    )?;
                }
                (None, Some(_)) => return Err(incomplete("min", "both bounds (min is empty)")),
                (Some(_), None) => return Err(incomplete("max", "both bounds (max is empty)")),
            }
        }
        Ok(space)
    }

    /// [`ParameterSpace::from_csv`] of a file.
    pub fn read(path: &Path) -> Result<Self, SpaceError> {
        Self::read_with(path, OutsideDefault::Error)
    }

    /// [`ParameterSpace::from_csv_with`] of a file.
    pub fn read_with(path: &Path, outside: OutsideDefault) -> Result<Self, SpaceError> {
        let text =
            std::fs::read_to_string(path).map_err(|source| SpaceError::Io { path: path.to_path_buf(), source })?;
        Self::from_csv_with(&text, &path.display().to_string(), outside)
    }

    /// The centre of every factor's range, `(min + max) / 2`, in the order of the factors.
    pub fn centre(&self) -> Vec<f64> {
        self.factors.iter().map(|f| 0.5 * (f.lower + f.upper)).collect()
    }

    /// The factors whose default lies outside their range (accepted with
    /// [`OutsideDefault::Allow`]).
    pub fn defaults_outside(&self) -> impl Iterator<Item = &Factor> {
        self.factors.iter().filter(|f| !(f.lower..=f.upper).contains(&f.default))
    }

    /// The warnings for [`Self::defaults_outside`]: each factor's table row, its default and
    /// range, and that the default is not used.
    pub fn outside_default_warnings(&self) -> Vec<String> {
        self.defaults_outside()
            .map(|f| {
                let at = f.origin.as_ref().map(|o| format!("{o}: ")).unwrap_or_default();
                format!(
                    "{at}the default of `{}` ({}) lies outside its range [{}, {}]; it is not used",
                    f.name, f.default, f.lower, f.upper
                )
            })
            .collect()
    }

    /// The factors and fixed values of `self` followed by those of `other` (e.g. the parameter
    /// table and the error table); a name in both is an error. (The factors of each were
    /// checked when it was built.)
    pub fn join(mut self, other: ParameterSpace) -> Result<Self, SpaceError> {
        for f in other.factors {
            self.push_factor(f, OutsideDefault::Allow)?;
        }
        for f in other.fixed {
            self.push_fixed(f)?;
        }
        Ok(self)
    }

    /// A space of factors and fixed values taken from spaces already checked (a default
    /// outside its range was accepted there), each name once.
    pub(crate) fn assembled(factors: Vec<Factor>, fixed: Vec<Fixed>) -> Result<Self, SpaceError> {
        let mut space = ParameterSpace::default();
        for f in factors {
            space.push_factor(f, OutsideDefault::Allow)?;
        }
        for f in fixed {
            space.push_fixed(f)?;
        }
        Ok(space)
    }

    fn origin_of(&self, name: &str) -> Option<Origin> {
        let f = self.factors.iter().find(|f| f.name == name).map(|f| f.origin.clone());
        let x = self.fixed.iter().find(|f| f.name == name).map(|f| f.origin.clone());
        f.or(x).map(|o| o.unwrap_or(Origin { file: "(given)".into(), row: 0 }))
    }

    fn check_new(&self, name: &str, at: &Option<Origin>) -> Result<Origin, SpaceError> {
        let at = at.clone().unwrap_or(Origin { file: "(given)".into(), row: 0 });
        match self.origin_of(name) {
            Some(first) => Err(SpaceError::Duplicate { at, name: name.to_string(), first }),
            None => Ok(at),
        }
    }

    fn push_fixed(&mut self, f: Fixed) -> Result<(), SpaceError> {
        self.check_new(&f.name, &f.origin)?;
        self.fixed.push(f);
        Ok(())
    }

    fn push_factor(&mut self, f: Factor, outside: OutsideDefault) -> Result<(), SpaceError> {
        let at = self.check_new(&f.name, &f.origin)?;
        let name = f.name.clone();
        if !f.lower.is_finite() || !f.upper.is_finite() || f.lower >= f.upper {
            return Err(SpaceError::EmptyRange { at, name, min: f.lower, max: f.upper });
        }
        if outside == OutsideDefault::Error && !(f.lower..=f.upper).contains(&f.default) {
            return Err(SpaceError::DefaultOutside { at, name, default: f.default, min: f.lower, max: f.upper });
        }
        if let Prior::TruncatedNormal { sd, .. } = f.prior {
            if !(sd > 0.0 && sd.is_finite()) {
                return Err(SpaceError::BadPriorSd { at, name, sd });
            }
        }
        self.factors.push(f);
        Ok(())
    }

    /// The number of coordinates.
    pub fn dim(&self) -> usize {
        self.factors.len()
    }

    /// The coordinates, in order.
    pub fn factors(&self) -> &[Factor] {
        &self.factors
    }

    /// The fixed values.
    pub fn fixed(&self) -> &[Fixed] {
        &self.fixed
    }

    /// The defaults of the factors: the nominal point.
    pub fn defaults(&self) -> Vec<f64> {
        self.factors.iter().map(|f| f.default).collect()
    }

    /// The point of natural values of the unbounded point `z`.
    pub fn from_unbounded(&self, z: &[f64]) -> Vec<f64> {
        self.factors.iter().zip(z).map(|(f, &z)| f.from_unbounded(z).0).collect()
    }

    /// The unbounded point of the natural point `x` (inside the bounds).
    pub fn to_unbounded(&self, x: &[f64]) -> Vec<f64> {
        self.factors.iter().zip(x).map(|(f, &x)| f.to_unbounded(x)).collect()
    }

    /// `Σ ln|dxᵢ/dzᵢ|` at the unbounded point `z`.
    pub fn log_jacobian(&self, z: &[f64]) -> f64 {
        self.factors.iter().zip(z).map(|(f, &z)| f.log_jacobian(z).0).sum()
    }

    /// The log prior density (normalised; the factors independent) at the natural point `x`.
    pub fn log_prior(&self, x: &[f64]) -> f64 {
        self.factors.iter().zip(x).map(|(f, &x)| f.log_prior(x).0).sum()
    }

    /// Whether every coordinate of `x` lies within its bounds.
    pub fn contains(&self, x: &[f64]) -> bool {
        x.len() == self.dim() && self.factors.iter().zip(x).all(|(f, x)| (f.lower..=f.upper).contains(x))
    }

    /// The space with only the factors named in `names` as coordinates (in the tables' order);
    /// the other factors become fixed values at their defaults. A name that is not a factor is
    /// an error with the closest factor's name.
    pub fn select(&self, names: &[String]) -> Result<Self, SpaceError> {
        for name in names {
            if !self.factors.iter().any(|f| &f.name == name) {
                let suggestion = self
                    .factors
                    .iter()
                    .map(|f| (strsim::damerau_levenshtein(&name.to_lowercase(), &f.name.to_lowercase()), &f.name))
                    .min_by_key(|(d, _)| *d)
                    .filter(|(d, n)| *d <= n.len().max(2) / 2)
                    .map(|(_, n)| n.clone());
                return Err(SpaceError::NotAFactor { name: name.clone(), suggestion });
            }
        }
        let (chosen, others): (Vec<&Factor>, Vec<&Factor>) = self.factors.iter().partition(|f| names.contains(&f.name));
        let fixed = others.into_iter().map(|f| Fixed {
            name: f.name.clone(),
            value: Some(f.default),
            origin: f.origin.clone(),
        });
        Ok(ParameterSpace {
            factors: chosen.into_iter().cloned().collect(),
            fixed: self.fixed.iter().cloned().chain(fixed).collect(),
        })
    }

    /// The point of the unit cube `u ∈ [0, 1]ᵈ` mapped linearly onto the box (for designs of
    /// sensitivity methods).
    pub fn from_unit(&self, u: &[f64]) -> Vec<f64> {
        self.factors.iter().zip(u).map(|(f, &u)| f.lower + (f.upper - f.lower) * u).collect()
    }
}
