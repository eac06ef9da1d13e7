//! What one run of the model needs, after r3PG's input preparation: the site, the species or
//! cohorts with their parameters and thinning schedules, the monthly climate of every simulated
//! month, and the six settings.
//!
//! Values that can be differentiated are of the model's number type `R`; calendar dates, the
//! soil class and the settings are integers.

use crate::catalogue::{Parameters, SizeDist};
use crate::real::Real;
use std::fmt;
use std::sync::Arc;

/// A calendar month.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct YearMonth {
    /// Calendar year.
    pub year: i32,
    /// 1..=12
    pub month: u32,
}

impl YearMonth {
    /// Parses `YYYY-MM`, `YYYY-M` or a valid date `YYYY-MM-DD` into its calendar month (the
    /// one parser of months in threepg: tables, observations, `--at` and objectives).
    pub fn parse(s: &str) -> Option<YearMonth> {
        let parts: Vec<&str> = s.split('-').collect();
        let number = |p: &str, max_len: usize| {
            (!p.is_empty() && p.len() <= max_len && p.bytes().all(|b| b.is_ascii_digit()))
                .then(|| p.parse::<u32>().ok())
                .flatten()
        };
        let (year, month) = match parts.as_slice() {
            [y, m] | [y, m, _] => (number(y, 4)?, number(m, 2)?),
            _ => return None,
        };
        if year == 0 || !(1..=12).contains(&month) {
            return None;
        }
        if let [_, _, d] = parts.as_slice() {
            let leap = year % 4 == 0 && (year % 100 != 0 || year % 400 == 0);
            let days = match month {
                2 if leap => 29,
                2 => 28,
                4 | 6 | 9 | 11 => 30,
                _ => 31,
            };
            if !(1..=days).contains(&number(d, 2)?) {
                return None;
            }
        }
        Some(YearMonth::new(year as i32, month))
    }

    /// The month `month` (1..=12) of `year`.
    pub fn new(year: i32, month: u32) -> Self {
        Self { year, month }
    }

    /// Months since year 0 (for differences).
    pub fn index(self) -> i64 {
        self.year as i64 * 12 + self.month as i64 - 1
    }

    /// The month `n` months later.
    pub fn plus(self, n: i64) -> Self {
        let i = self.index() + n;
        Self { year: i.div_euclid(12) as i32, month: (i.rem_euclid(12) + 1) as u32 }
    }

    /// Days in the month (Gregorian calendar).
    pub fn days(self) -> u32 {
        let leap = (self.year % 4 == 0 && self.year % 100 != 0) || self.year % 400 == 0;
        match self.month {
            2 if leap => 29,
            2 => 28,
            4 | 6 | 9 | 11 => 30,
            _ => 31,
        }
    }

    /// The last day of the month as `YYYY-MM-DD`: the date r3PG's data frame gives an output
    /// month.
    pub fn end_date(self) -> String {
        format!("{:04}-{:02}-{:02}", self.year, self.month, self.days())
    }

    /// Days since 1970-01-01 of the last day of the month (proleptic Gregorian calendar).
    pub fn end_days(self) -> i64 {
        // the first day of the next month, minus one (days_from_civil, H. Hinnant)
        let next = self.plus(1);
        let (m, y) = (next.month as i64, if next.month <= 2 { next.year - 1 } else { next.year } as i64);
        let era = y.div_euclid(400);
        let yoe = y - era * 400;
        let doy = (153 * ((m + 9) % 12) + 2) / 5;
        let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
        era * 146097 + doe - 719468 - 1
    }
}

impl fmt::Display for YearMonth {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:04}-{:02}", self.year, self.month)
    }
}

/// 3-PGpjs (setting value 1) or 3-PGmix (setting value 2) form of a sub-model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SubModel {
    /// 3-PGpjs (Sands & Landsberg 2002), setting value 1.
    Pjs,
    /// 3-PGmix (Forrester & Tang 2016), setting value 2.
    Mix,
}

/// Height and live-crown-length allometry.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum HeightModel {
    /// 1: power law `h = aH · D^nHB · C^nHC`.
    Power,
    /// 2: Michajlow–Schumacher `h = 1.3 + aH · e^(−nHB/D) + nHC · C · D`.
    Exponential,
}

/// The six settings of `run_3PG`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Settings {
    /// Light interception model (setting 1: 3-PGpjs, 2: 3-PGmix).
    pub light_model: SubModel,
    /// Transpiration model (setting 1: 3-PGpjs, 2: 3-PGmix).
    pub transp_model: SubModel,
    /// Physiological modifier model (setting 1: 3-PGpjs, 2: 3-PGmix).
    pub phys_model: SubModel,
    /// Height and live-crown-length allometry.
    pub height_model: HeightModel,
    /// Weibull size-distribution bias correction.
    pub correct_bias: bool,
    /// δ13C diagnostics.
    pub calculate_d13c: bool,
}

impl Default for Settings {
    /// r3PG's defaults: 1, 1, 1, 1, 0, 0.
    fn default() -> Self {
        Self {
            light_model: SubModel::Pjs,
            transp_model: SubModel::Pjs,
            phys_model: SubModel::Pjs,
            height_model: HeightModel::Power,
            correct_bias: false,
            calculate_d13c: false,
        }
    }
}

/// Names of the settings, in r3PG's positional order.
pub const SETTING_NAMES: [&str; 6] =
    ["light_model", "transp_model", "phys_model", "height_model", "correct_bias", "calculate_d13c"];

impl Settings {
    /// Sets the setting `name` from its r3PG integer value; `Err` names the allowed values.
    pub fn set(&mut self, name: &str, value: i64) -> Result<(), String> {
        let sub = |v| match v {
            1 => Ok(SubModel::Pjs),
            2 => Ok(SubModel::Mix),
            _ => Err(format!("setting {name} = {v}: allowed values are 1 (3-PGpjs) and 2 (3-PGmix)")),
        };
        let flag = |v| match v {
            0 => Ok(false),
            1 => Ok(true),
            _ => Err(format!("setting {name} = {v}: allowed values are 0 (off) and 1 (on)")),
        };
        match name {
            "light_model" => self.light_model = sub(value)?,
            "transp_model" => self.transp_model = sub(value)?,
            "phys_model" => self.phys_model = sub(value)?,
            "height_model" => {
                self.height_model = match value {
                    1 => HeightModel::Power,
                    2 => HeightModel::Exponential,
                    v => {
                        return Err(format!(
                            "setting height_model = {v}: allowed values are 1 (power law) and 2 (exponential)"
                        ))
                    }
                }
            }
            "correct_bias" => self.correct_bias = flag(value)?,
            "calculate_d13c" => self.calculate_d13c = flag(value)?,
            _ => {
                return Err(format!("unknown setting `{name}`; the settings are {}", SETTING_NAMES.join(", ")));
            }
        }
        Ok(())
    }

    /// The r3PG integer values, in [`SETTING_NAMES`] order.
    pub fn values(&self) -> [i64; 6] {
        let sub = |s| match s {
            SubModel::Pjs => 1,
            SubModel::Mix => 2,
        };
        [
            sub(self.light_model),
            sub(self.transp_model),
            sub(self.phys_model),
            match self.height_model {
                HeightModel::Power => 1,
                HeightModel::Exponential => 2,
            },
            self.correct_bias as i64,
            self.calculate_d13c as i64,
        ]
    }
}

/// Declares an input struct whose numbers of type `$T` are listed once, here, and generates
/// from that list their names (`$NAMES`, in declaration order) and the lookups by name that the
/// command line, the gradients and the parameter spaces use.
macro_rules! named_numbers {
    (
        $(#[$meta:meta])*
        pub struct $S:ident<R> {
            numbers: $T:ty, $NAMES:ident;
            $( $(#[$fmeta:meta])* $f:ident, )*
        }
        $( others { $( $(#[$ometa:meta])* $o:ident: $ot:ty, )* } )?
    ) => {
        $(#[$meta])*
        pub struct $S<R> {
            $( $(#[$fmeta])* pub $f: $T, )*
            $( $( $(#[$ometa])* pub $o: $ot, )* )?
        }

        impl<R> $S<R> {
            /// The names of the numbers, in declaration order.
            pub const $NAMES: &'static [&'static str] = &[$( stringify!($f), )*];

            /// The number named `name`, if there is one.
            pub fn number(&self, name: &str) -> Option<&$T> {
                match name {
                    $( stringify!($f) => Some(&self.$f), )*
                    _ => None,
                }
            }

            /// The reader of the number named `name`, if there is one (to look a name up once
            /// and read that number of many values).
            pub fn accessor(name: &str) -> Option<fn(&Self) -> &$T> {
                match name {
                    $( stringify!($f) => Some(|x: &Self| &x.$f), )*
                    _ => None,
                }
            }

            /// A mutable reference to the number named `name`, if there is one.
            pub fn number_mut(&mut self, name: &str) -> Option<&mut $T> {
                match name {
                    $( stringify!($f) => Some(&mut self.$f), )*
                    _ => None,
                }
            }

            /// The value whose numbers are `number(name)` for each of the names, with the
            /// other fields as given.
            pub fn from_numbers(
                mut number: impl FnMut(&'static str) -> $T,
                $( $( $o: $ot, )* )?
            ) -> Self {
                Self { $( $f: number(stringify!($f)), )* $( $( $o, )* )? }
            }
        }

        impl<R> $S<R>
        where
            $( $( $ot: Clone, )* )?
        {
            /// `f(self.x, other.x)` for every number `x`, the other fields from `self`.
            #[inline(always)]
            pub fn zip_with(&self, other: &Self, mut f: impl FnMut(&$T, &$T) -> $T) -> Self {
                Self { $( $f: f(&self.$f, &other.$f), )* $( $( $o: self.$o.clone(), )* )? }
            }
        }
    };
}

named_numbers! {
    /// The site (r3PG's `site` table).
    #[derive(Debug, Clone, PartialEq)]
    pub struct Site<R> {
        numbers: R, NUMBERS;
        /// Latitude, degrees (north positive).
        latitude,
        /// Altitude, m a.s.l. (r3PG truncates it to an integer).
        altitude,
        /// Initial available soil water, mm.
        asw_i,
        /// Minimum available soil water (mm).
        asw_min,
        /// Maximum available soil water (mm).
        asw_max,
    }
    others {
        /// −1 (use SWconst/SWpower), 0 (no soil-water effect), 1 sand … 4 clay.
        soil_class: i32,
        /// First simulated month (month 1 of the output holds the initial state).
        from: YearMonth,
    }
}

named_numbers! {
    /// One thinning event of a species (a row of r3PG's `thinning` table).
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct Thinning<R> {
        numbers: R, FIELDS;
        /// Stand age (years) from which the event is carried out.
        age,
        /// Stems left after thinning, trees/ha.
        stems_n,
        /// Mass of a removed tree relative to the mean tree, for stem, root and foliage.
        stem,
        /// Relative mass of a removed tree's roots.
        root,
        /// Relative mass of a removed tree's foliage.
        foliage,
    }
}

named_numbers! {
    /// One species or cohort (a row of r3PG's `species` table with its parameter columns).
    #[derive(Debug, Clone, PartialEq)]
    pub struct Species<R> {
        numbers: R, INITIAL;
        /// Site fertility rating FR, 0..1.
        fertility,
        /// Stems (trees/ha) at the simulation start (or when planted later).
        stems_n,
        /// Stem biomass at the start (t DM/ha).
        biom_stem,
        /// Root biomass at the start (t DM/ha).
        biom_root,
        /// Foliage biomass at the start (t DM/ha).
        biom_foliage,
    }
    others {
        /// Species name, as in r3PG's tables.
        name: String,
        /// Planting month.
        planted: YearMonth,
        /// The 82 species parameters.
        parameters: Parameters<R>,
        /// The 30 size-distribution coefficients.
        size_dist: SizeDist<R>,
        /// Thinning events in age order.
        thinning: Vec<Thinning<R>>,
    }
}

named_numbers! {
    /// Monthly climate, one entry per simulated month (entry 0 is the initial-state month, whose
    /// values only appear in the output).
    #[derive(Debug, Clone, PartialEq, Default)]
    pub struct Climate<R> {
        numbers: Vec<R>, VARIABLES;
        /// Mean daily minimum temperature, °C.
        tmp_min,
        /// Mean daily maximum temperature (°C).
        tmp_max,
        /// Mean daily temperature (°C).
        tmp_ave,
        /// Precipitation, mm/month.
        prcp,
        /// Solar radiation, MJ m⁻² d⁻¹.
        srad,
        /// Frost days per month.
        frost_days,
        /// Mean daytime vapour pressure deficit, mbar.
        vpd_day,
        /// Atmospheric CO2, ppm.
        co2,
        /// δ13C of atmospheric CO2, ‰.
        d13catm,
    }
}

impl<R> Climate<R> {
    /// Number of months.
    pub fn len(&self) -> usize {
        self.srad.len()
    }

    /// Whether there are no months.
    pub fn is_empty(&self) -> bool {
        self.srad.is_empty()
    }
}

/// Everything one run needs.
#[derive(Debug, Clone, PartialEq)]
pub struct Inputs<R> {
    /// The site.
    pub site: Site<R>,
    /// The species or cohorts.
    pub species: Vec<Species<R>>,
    /// The monthly climate, shared: the runs of one stand (parameter sets, draws) hold one
    /// copy, and the batch engine sees that they share it without comparing it.
    pub climate: Arc<Climate<R>>,
    /// The six settings.
    pub settings: Settings,
}

impl<R: Real> Inputs<R> {
    /// Number of simulated months (including the initial-state month).
    pub fn n_months(&self) -> usize {
        self.climate.len()
    }

    /// The calendar month of row `ii` (0-based).
    /// The output row (0-based; 0 = the initial state) that `text` names: `last`, `first` or a
    /// simulated month `YYYY-MM`. `Err` says why not, naming the simulated range.
    pub fn output_row(&self, text: &str) -> Result<usize, String> {
        let n = self.n_months();
        let date = match text {
            "last" => return Ok(n - 1),
            "first" => return Ok(0),
            date => date,
        };
        let month = YearMonth::parse(date).ok_or_else(|| format!("`{date}` is not last, first or YYYY-MM"))?;
        let row = month.index() - self.site.from.index();
        if row < 0 || row >= n as i64 {
            return Err(format!("{date} is not a simulated month ({}..{})", self.date(0), self.date(n - 1)));
        }
        Ok(row as usize)
    }

    /// The calendar month of row `ii` (0-based).
    pub fn date(&self, ii: usize) -> YearMonth {
        self.site.from.plus(ii as i64)
    }
}

impl Inputs<f64> {
    /// The same inputs in another number type.
    pub fn lift<R: Real>(&self) -> Inputs<R> {
        Inputs::gather(
            std::slice::from_ref(self),
            |value| R::cst(value(self)),
            |climates| {
                Arc::new(Climate::gather(climates, |columns| columns[0].iter().map(|&x| R::cst(x)).collect(), R::cst))
            },
        )
    }

    /// Inputs of another number type built number by number from `runs` (at least one), with
    /// the structure of the first (its species, thinning events, months, settings; the
    /// caller checks that the others have the same): each number is `value(get)`, where `get`
    /// reads that number of a run. Every number is reached through the lists of
    /// [`Site::NUMBERS`], [`Species::INITIAL`], [`Thinning::FIELDS`] and the parameter
    /// catalogues, so a field added to a declaration is carried here too; the climate is
    /// `climate` of the runs' climates (in the order of `runs`), for example
    /// [`Climate::gather`]. [`Inputs::lift`] (one run) and threepg-batch's `pack` (one run per
    /// SIMD lane) are built on it.
    ///
    /// # Panics
    /// If `runs` is empty (a programming error).
    pub fn gather<R>(
        runs: &[Inputs<f64>],
        value: impl Fn(&dyn Fn(&Inputs<f64>) -> f64) -> R,
        climate: impl FnOnce(&[&Climate<f64>]) -> Arc<Climate<R>>,
    ) -> Inputs<R> {
        let r0 = &runs[0];
        let species = (0..r0.species.len())
            .map(|s| {
                let sp0 = &r0.species[s];
                Species::from_numbers(
                    |name| {
                        let get = Species::accessor(name).expect("a number of Species");
                        value(&|r| *get(&r.species[s]))
                    },
                    sp0.name.clone(),
                    sp0.planted,
                    Parameters::build(|get| value(&|r| get(&r.species[s].parameters))),
                    SizeDist::build(|get| value(&|r| get(&r.species[s].size_dist))),
                    (0..sp0.thinning.len())
                        .map(|e| {
                            Thinning::from_numbers(|name| {
                                let get = Thinning::accessor(name).expect("a number of Thinning");
                                value(&|r| *get(&r.species[s].thinning[e]))
                            })
                        })
                        .collect(),
                )
            })
            .collect();
        let climates: Vec<&Climate<f64>> = runs.iter().map(|r| &*r.climate).collect();
        Inputs {
            site: Site::from_numbers(
                |name| {
                    let get = Site::accessor(name).expect("a number of Site");
                    value(&|r| *get(&r.site))
                },
                r0.site.soil_class,
                r0.site.from,
            ),
            species,
            climate: climate(&climates),
            settings: r0.settings,
        }
    }
}

impl Climate<f64> {
    /// A climate of another number type from `climates` (at least one, all of the first's
    /// length), series by series (every series is reached through [`Climate::VARIABLES`]): a
    /// series is `series(columns)`, from the climates' columns of it (one slice per climate),
    /// which builds month by month the number whose parts (lanes) are those climates' values
    /// of that month (a transposition in one loop); a series that every climate has bit for
    /// bit (one climate shared by the runs of a stand: then without comparing it) is
    /// `shared(x)` month by month instead, which must give the number that has `x` in every
    /// part (a broadcast instead of a gather).
    ///
    /// # Panics
    /// If `climates` is empty (a programming error).
    pub fn gather<R>(
        climates: &[&Climate<f64>],
        series: impl Fn(&[&[f64]]) -> Vec<R>,
        shared: impl Fn(f64) -> R,
    ) -> Climate<R> {
        let c0 = climates[0];
        Climate::from_numbers(|name| {
            let get = Climate::accessor(name).expect("a climate series");
            let s0 = get(c0);
            let same = |s: &Vec<f64>| {
                std::ptr::eq(s, s0) || s.len() == s0.len() && s.iter().zip(s0).all(|(a, b)| a.to_bits() == b.to_bits())
            };
            if climates[1..].iter().all(|c| same(get(c))) {
                s0.iter().map(|&x| shared(x)).collect()
            } else {
                let columns: Vec<&[f64]> = climates.iter().map(|c| &get(c)[..s0.len()]).collect();
                series(&columns)
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn year_month_arithmetic() {
        let a = YearMonth::new(2001, 11);
        assert_eq!(a.plus(2), YearMonth::new(2002, 1));
        assert_eq!(a.plus(-11), YearMonth::new(2000, 12));
        assert_eq!(a.to_string(), "2001-11");
    }

    #[test]
    fn settings_reject_values_outside_their_domain() {
        let mut s = Settings::default();
        assert!(s.set("light_model", 3).unwrap_err().contains("allowed values are 1"));
        assert!(s.set("correct_bias", 2).is_err());
        assert!(s.set("lightmodel", 1).unwrap_err().contains("unknown setting"));
        s.set("height_model", 2).unwrap();
        assert_eq!(s.values(), [1, 1, 1, 2, 0, 0]);
    }

    /// Every named number of two runs: `(name, value in run a, value in run b)`.
    fn named(i: &Inputs<f64>) -> Vec<(String, f64)> {
        let mut v: Vec<(String, f64)> = Vec::new();
        v.extend(Site::<f64>::NUMBERS.iter().map(|n| (format!("site:{n}"), *i.site.number(n).unwrap())));
        for (s, sp) in i.species.iter().enumerate() {
            v.extend(Species::<f64>::INITIAL.iter().map(|n| (format!("{s}:{n}"), *sp.number(n).unwrap())));
            for (e, t) in sp.thinning.iter().enumerate() {
                v.extend(Thinning::<f64>::FIELDS.iter().map(|n| (format!("{s}:{e}:{n}"), *t.number(n).unwrap())));
            }
        }
        for n in Climate::<f64>::VARIABLES {
            v.extend(i.climate.number(n).unwrap().iter().enumerate().map(|(m, x)| (format!("{n}:{m}"), *x)));
        }
        v
    }

    #[test]
    fn gather_carries_every_named_number_of_every_run() {
        let mut a = crate::example::inputs();
        a.species[0].thinning = vec![Thinning { age: 20.0, stems_n: 500.0, stem: 0.9, root: 0.9, foliage: 0.9 }];
        // give every named number of run b its own value, through the names
        let mut b = a.clone();
        let mut k = 0.0;
        let mut next = || {
            k += 1.0;
            k
        };
        for n in Site::<f64>::NUMBERS {
            *b.site.number_mut(n).unwrap() = next();
        }
        for n in Species::<f64>::INITIAL {
            *b.species[0].number_mut(n).unwrap() = next();
        }
        for n in Thinning::<f64>::FIELDS {
            *b.species[0].thinning[0].number_mut(n).unwrap() = next();
        }
        for n in Climate::<f64>::VARIABLES {
            for x in Arc::make_mut(&mut b.climate).number_mut(n).unwrap() {
                *x = next();
            }
        }
        let expected_b = named(&b);
        assert!(expected_b.len() > 20 && expected_b.iter().zip(&named(&a)).all(|(x, y)| x.1 != y.1));
        let runs = [a.clone(), b];
        let pick =
            |k: usize| move |c: &[&Climate<f64>]| Arc::new(Climate::gather(c, |columns| columns[k].to_vec(), |x| x));
        let first = Inputs::gather(&runs, |get| get(&runs[0]), pick(0));
        let second = Inputs::gather(&runs, |get| get(&runs[1]), pick(1));
        assert_eq!(named(&first), named(&a));
        assert_eq!(named(&second), expected_b);
        assert_eq!(first, a.lift::<f64>());
        // a climate series that every run has bit for bit goes through `shared` (here marked by
        // its sign), the other numbers and a series that differs in one run (-0 and 0) through
        // `value`
        let mut c = a.clone();
        let cc = Arc::make_mut(&mut c.climate);
        cc.prcp[3] = -cc.prcp[3] * 0.0;
        Arc::make_mut(&mut a.climate).prcp[3] *= 0.0;
        let mark = |c: &[&Climate<f64>]| Arc::new(Climate::gather(c, |columns| columns[0].to_vec(), |x| -x - 1.0));
        let two = [a.clone(), c];
        let marked = Inputs::gather(&two, |get| get(&two[0]), mark);
        assert!(marked.climate.tmp_min.iter().zip(&a.climate.tmp_min).all(|(m, x)| *m == -x - 1.0));
        assert_eq!(marked.climate.prcp, a.climate.prcp);
        assert_eq!(marked.site, a.site);
        // runs that share one climate (clones of one stand) go through `shared` in every series
        let shared = [a.clone(), a.clone()];
        assert!(Arc::ptr_eq(&shared[0].climate, &shared[1].climate));
        let marked = Inputs::gather(&shared, |get| get(&shared[0]), mark);
        assert!(marked.climate.prcp.iter().zip(&a.climate.prcp).all(|(m, x)| *m == -x - 1.0));
        // the lookups by name reach the same fields as the declarations
        assert_eq!(a.site.number("asw_max"), Some(&a.site.asw_max));
        assert_eq!(a.site.number("soil_class"), None);
        assert_eq!(Climate::<f64>::accessor("prcp").unwrap()(&a.climate), &a.climate.prcp);
        let t = a.species[0].thinning[0];
        let zipped = t.zip_with(&Thinning { age: 1.0, stems_n: 2.0, stem: 3.0, root: 4.0, foliage: 5.0 }, |x, y| x + y);
        assert_eq!(zipped, Thinning { age: 21.0, stems_n: 502.0, stem: 3.9, root: 4.9, foliage: 5.9 });
    }
}

/// One observed value of an output variable (for plots and the log-likelihood of
/// observations), matched to the output row of its calendar month.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation {
    /// Calendar month of the observation.
    pub date: YearMonth,
    /// Species index (0-based, in the order of the species table).
    pub species: usize,
    /// The observed output variable.
    pub variable: crate::catalogue::Var,
    /// In the variable's unit (`threepg variables`).
    pub value: f64,
}
