//! The model's catalogues: the 82 species parameters, the 30 size-distribution coefficients and
//! the 106 output variables, with r3PG's names, order, defaults and units.
//!
//! Names, defaults and units are the published 3-PG figures (Sands & Landsberg 2002; Forrester
//! & Tang 2016; r3PG 0.1.7, Trotsiuk et al. 2020); the one-line descriptions are ours.

use crate::real::Real;

/// What the catalogue knows about one parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParameterInfo {
    /// r3PG's name, as in the first column of its parameter tables.
    pub name: &'static str,
    /// r3PG's default (the original 3-PG *Eucalyptus globulus* set).
    pub default: f64,
    /// Unit, as r3PG writes it.
    pub unit: &'static str,
    /// One-line description.
    pub description: &'static str,
}

/// What the catalogue knows about one output variable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutputInfo {
    /// r3PG's output group index (1..10) and slot within the group.
    pub group_id: u8,
    /// Slot within the output group (1-based).
    pub variable_id: u8,
    /// r3PG's output name.
    pub name: &'static str,
    /// r3PG's output group name (`stand`, `stocks`, ...).
    pub group: &'static str,
    /// Unit, as r3PG writes it.
    pub unit: &'static str,
    /// One-line description.
    pub description: &'static str,
}

macro_rules! parameter_struct {
    ($(#[$meta:meta])* $Struct:ident, $TABLE:ident, $( $name:ident = $default:expr, $unit:expr, $desc:expr; )*) => {
        $(#[$meta])*
        #[allow(non_snake_case)]
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct $Struct<R> {
            $( #[doc = $desc] #[doc = concat!("Unit: ", $unit, ".")] pub $name: R, )*
        }

        /// The catalogue of this table, in r3PG's row order.
        pub const $TABLE: &[ParameterInfo] = &[
            $( ParameterInfo { name: stringify!($name), default: $default, unit: $unit, description: $desc }, )*
        ];

        #[allow(non_snake_case)]
        impl<R: Copy> $Struct<R> {
            /// Number of entries in the table.
            pub const LEN: usize = $TABLE.len();

            /// Builds the table from values in catalogue order.
            ///
            /// # Panics
            /// If `values` does not have exactly [`Self::LEN`] entries (a programming error).
            #[allow(unused_assignments)]
            pub fn from_slice(values: &[R]) -> Self {
                assert_eq!(values.len(), Self::LEN, concat!(stringify!($Struct), ": wrong number of values"));
                let mut i = 0;
                $( let $name = values[i]; i += 1; )*
                Self { $( $name, )* }
            }

            /// The values in catalogue order.
            pub fn to_vec(&self) -> Vec<R> {
                vec![$( self.$name, )*]
            }

            /// A table of another number type built entry by entry: `f` gets each entry's
            /// accessor (to read that entry of one or several tables, e.g. one per SIMD lane).
            pub fn build<S>(mut f: impl FnMut(&dyn Fn(&Self) -> R) -> S) -> $Struct<S> {
                $Struct { $( $name: f(&|t: &Self| t.$name), )* }
            }

            /// Applies `f` to every value (e.g. to lift `f64` parameters into another number type).
            pub fn map<S>(&self, mut f: impl FnMut(R) -> S) -> $Struct<S> {
                $Struct { $( $name: f(self.$name), )* }
            }

            /// A mutable reference to the value named `name`, if the table has it.
            pub fn get_mut(&mut self, name: &str) -> Option<&mut R> {
                match name {
                    $( stringify!($name) => Some(&mut self.$name), )*
                    _ => None,
                }
            }

            /// The value named `name`, if the table has it.
            pub fn get(&self, name: &str) -> Option<R> {
                match name {
                    $( stringify!($name) => Some(self.$name), )*
                    _ => None,
                }
            }
        }

        impl $Struct<f64> {
            /// r3PG's defaults for every entry.
            pub fn defaults() -> Self {
                Self { $( $name: $default, )* }
            }
        }

        impl Default for $Struct<f64> {
            fn default() -> Self {
                Self::defaults()
            }
        }
    };
}

macro_rules! species_parameters {
    ($($body:tt)*) => {
        parameter_struct! {
            /// The 82 species parameters of 3-PG, by r3PG name (one value per species).
            Parameters, PARAMETERS, $($body)*
        }
    };
}

macro_rules! size_dist_parameters {
    ($($body:tt)*) => {
        parameter_struct! {
            /// The 30 coefficients of the Weibull size-distribution models used by the bias
            /// correction (`correct_bias = 1`), by r3PG name (one value per species).
            SizeDist, SIZE_DIST, $($body)*
        }
    };
}

macro_rules! output_variables {
    ($( $g:expr, $v:expr, $name:ident, $group:expr, $unit:expr, $desc:expr; )*) => {
        /// One output variable of the model (r3PG's names).
        #[allow(non_camel_case_types)]
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        #[repr(u8)]
        pub enum Var {
            $( #[doc = $desc] $name, )*
        }

        /// The output catalogue in r3PG's order (by group, then slot).
        pub const OUTPUTS: &[OutputInfo] = &[
            $( OutputInfo { group_id: $g, variable_id: $v, name: stringify!($name), group: $group, unit: $unit, description: $desc }, )*
        ];

        impl Var {
            /// Every variable, in catalogue order.
            pub const ALL: &'static [Var] = &[$( Var::$name, )*];

            /// Catalogue entry of this variable.
            pub fn info(self) -> &'static OutputInfo {
                &OUTPUTS[self as usize]
            }

            /// The variable with r3PG's name `name`.
            pub fn from_name(name: &str) -> Option<Var> {
                match name {
                    $( stringify!($name) => Some(Var::$name), )*
                    _ => None,
                }
            }
        }
    };
}

include!("catalogue_data.rs");

/// Number of output variables r3PG writes.
pub const N_OUTPUTS: usize = OUTPUTS.len();

impl Var {
    /// r3PG's name of the variable.
    pub fn name(self) -> &'static str {
        self.info().name
    }
}

/// Output groups in r3PG's order.
pub const GROUPS: &[&str] = &[
    "climate",
    "stand",
    "canopy",
    "stocks",
    "modifiers",
    "production",
    "water_use",
    "mortality_management",
    "wood_delta",
    "weibull",
];

/// Lifts a table of `f64` into the model's number type.
pub fn lift<R: Real>(p: &Parameters<f64>) -> Parameters<R> {
    p.map(R::cst)
}

/// The largest magnitude that is plausible for a species parameter or size-distribution
/// coefficient: none of 3-PG's comes near it, and values beyond it overflow the model's
/// arithmetic into Inf and NaN. Input tables warn about larger values; tables of parameter sets
/// reject them.
pub const PLAUSIBLE_MAGNITUDE: f64 = 1e6;

/// `" (did you mean `a` or `b`?)"` naming the `candidates` closest to `name`, or `""` when none
/// is close (case-insensitive edit distance at most 1 for short names, 2 for names of 5 or more
/// characters).
pub fn did_you_mean<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> String {
    let lower = name.to_lowercase();
    let limit = if lower.chars().count() >= 5 { 2 } else { 1 };
    let mut close: Vec<(usize, &str)> = candidates
        .into_iter()
        .map(|c| (edit_distance(&lower, &c.to_lowercase()), c))
        .filter(|&(d, _)| d <= limit)
        .collect();
    close.sort_by_key(|&(d, _)| d);
    let names: Vec<String> = close.iter().take(3).map(|(_, c)| format!("`{c}`")).collect();
    if names.is_empty() {
        String::new()
    } else {
        format!(" (did you mean {}?)", names.join(" or "))
    }
}

/// Levenshtein distance between two strings, counted in characters.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut previous: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut current = vec![i + 1; b.len() + 1];
        for (j, &cb) in b.iter().enumerate() {
            let substitution = previous[j] + usize::from(ca != cb);
            current[j + 1] = substitution.min(previous[j + 1] + 1).min(current[j] + 1);
        }
        previous = current;
    }
    previous[b.len()]
}

#[cfg(test)]
mod tests {
    #[test]
    fn edit_distances() {
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("aws", "aws"), 0);
    }

    use super::*;

    #[test]
    fn catalogue_sizes_match_r3pg() {
        assert_eq!(PARAMETERS.len(), 82);
        assert_eq!(SIZE_DIST.len(), 30);
        assert_eq!(OUTPUTS.len(), 106);
        assert_eq!(PARAMETERS[0].name, "pFS2");
        assert_eq!(PARAMETERS[81].name, "molPAR_MJ");
        assert_eq!(Parameters::defaults().Qa, -90.0);
        assert_eq!(Var::from_name("biom_stem"), Some(Var::biom_stem));
        assert_eq!(Var::biom_stem.info().group_id, 4);
    }

    #[test]
    fn outputs_are_ordered_by_group_and_slot() {
        for w in OUTPUTS.windows(2) {
            assert!((w[0].group_id, w[0].variable_id) < (w[1].group_id, w[1].variable_id));
            assert_eq!(GROUPS[w[0].group_id as usize - 1], w[0].group);
        }
    }

    #[test]
    fn round_trip_by_name() {
        let mut p = Parameters::defaults();
        *p.get_mut("aWS").unwrap() = 0.5;
        assert_eq!(p.aWS, 0.5);
        assert_eq!(Parameters::from_slice(&p.to_vec()), p);
        assert!(p.get("nope").is_none());
    }
}
