//! The per-species parameter tables (r3PG's `prepare_parameters` and `prepare_sizeDist`), and the
//! checks of parameter values against the settings that use them.
//!
//! Both tables have a first column `parameter` naming a catalogue entry in each row, and one
//! column per species. A parameter without a row keeps r3PG's default; an empty cell is an NA,
//! which r3PG passes on to the model as it is (we pass NaN), replacing the default. An NA is an
//! error only where the chosen settings make the model use that parameter.

use crate::error::{did_you_mean, InputError, Location, Num};
use crate::table::Table;
use threepg_core::catalogue::PLAUSIBLE_MAGNITUDE;
use threepg_core::{HeightModel, ParameterInfo, Parameters, Settings, Species, SubModel, PARAMETERS, SIZE_DIST};

/// One of the two per-species tables: its name and catalogue.
pub(crate) struct Kind {
    /// The table's name in r3PG (`run_3PG`'s argument).
    name: &'static str,
    catalogue: &'static [ParameterInfo],
    /// What a species without a column gets.
    defaults: &'static str,
}

/// The 82 species parameters.
pub(crate) const PARAMETER_TABLE: Kind = Kind {
    name: "parameters",
    catalogue: PARAMETERS,
    defaults: "r3PG's default parameters (the original 3-PG Eucalyptus globulus set)",
};

/// The 30 size-distribution coefficients.
pub(crate) const SIZE_DIST_TABLE: Kind =
    Kind { name: "size_dist", catalogue: SIZE_DIST, defaults: "r3PG's default size-distribution coefficients (all 0)" };

/// A per-species table merged with the catalogue defaults: the values of every species in
/// catalogue order, and where each came from.
pub(crate) struct SpeciesValues {
    kind: &'static Kind,
    species: Vec<String>,
    /// `values[s][j]`: species `s`, catalogue entry `j`.
    pub(crate) values: Vec<Vec<f64>>,
    /// The table's source, if a table was given.
    source: Option<String>,
    /// The table row (as the user sees it) of each catalogue entry, if the table has one.
    rows: Vec<Option<usize>>,
    /// Whether the table has a column for each species.
    has_column: Vec<bool>,
}

impl SpeciesValues {
    /// Merges `table` (r3PG's `NULL` when `None`) into the defaults of `kind` for `species`.
    pub(crate) fn read(
        kind: &'static Kind,
        table: Option<&Table>,
        species: &[String],
        warnings: &mut Vec<String>,
    ) -> Result<Self, InputError> {
        let defaults: Vec<f64> = kind.catalogue.iter().map(|p| p.default).collect();
        let mut out = SpeciesValues {
            kind,
            species: species.to_vec(),
            values: vec![defaults; species.len()],
            source: None,
            rows: vec![None; kind.catalogue.len()],
            has_column: vec![false; species.len()],
        };
        let Some(table) = table else { return Ok(out) };
        out.source = Some(table.source.clone());
        let whole = || Location::table(&table.source);

        let first = table.headers.first().map_or("", String::as_str);
        if first != "parameter" {
            return Err(InputError::invalid(
                whole().column(first),
                "the first column must be named `parameter`; it names a parameter in each row, and the other \
                 columns are named after the species",
            ));
        }
        let mut columns = Vec::new();
        for (c, header) in table.headers.iter().enumerate().skip(1) {
            if header.is_empty() {
                return Err(InputError::invalid(
                    whole(),
                    format!("column {} has no name; the columns after `parameter` are named after the species", c + 1),
                ));
            }
            let Some(s) = species.iter().position(|n| n == header) else {
                return Err(InputError::invalid(
                    whole().column(header),
                    format!(
                        "`{header}` is not in the species table{} (r3PG would ignore this column silently); the species are {}",
                        did_you_mean(header, species.iter().map(String::as_str)),
                        species.join(", ")
                    ),
                ));
            };
            if out.has_column[s] {
                return Err(InputError::invalid(whole().column(header), "the species has two columns"));
            }
            out.has_column[s] = true;
            columns.push((c, s));
        }
        for row in 0..table.rows.len() {
            let name = table.required_text(row, 0)?;
            let Some(j) = kind.catalogue.iter().position(|p| p.name == name) else {
                let close = did_you_mean(&name, kind.catalogue.iter().map(|p| p.name));
                let hint = if close.is_empty() {
                    format!(
                        "; the names in a {} table are {}",
                        kind.name,
                        kind.catalogue.iter().map(|p| p.name).collect::<Vec<_>>().join(", ")
                    )
                } else {
                    close
                };
                return Err(InputError::invalid(table.at(row, 0), format!("unknown parameter `{name}`{hint}")));
            };
            if let Some(first) = out.rows[j] {
                return Err(InputError::invalid(
                    table.at(row, 0),
                    format!("parameter `{name}` is already given in row {first}; give each parameter once"),
                ));
            }
            out.rows[j] = Some(table.rows[row].number);
            for &(c, s) in &columns {
                let value = table.number(row, c).map_err(|e| e.with_parameter(&name))?.unwrap_or(f64::NAN);
                if value.abs() > PLAUSIBLE_MAGNITUDE {
                    warnings.push(format!(
                        "{}: {name} = {} is implausibly large (more than {PLAUSIBLE_MAGNITUDE:e} in magnitude); the \
                         model's arithmetic may overflow into Inf and NaN",
                        table.at(row, c).parameter(&name),
                        table.text(row, c)
                    ));
                }
                out.values[s][j] = value;
            }
        }
        for (name, _) in species.iter().zip(&out.has_column).filter(|(_, &has)| !has) {
            warnings.push(format!("{}: no column for species `{name}`, which gets {}", table.source, kind.defaults));
        }
        Ok(out)
    }

    /// Where the value of entry `j` of species `s` came from.
    fn location(&self, s: usize, j: usize) -> Location {
        let name = self.kind.catalogue[j].name;
        match (&self.source, self.rows[j]) {
            (Some(source), Some(row)) if self.has_column[s] => {
                Location::table(source).row(row).parameter(name).column(&self.species[s])
            }
            _ => Location::table(format!("{} (r3PG default)", self.kind.name)).parameter(name).column(&self.species[s]),
        }
    }

    /// [`Self::location`] of the entry named `name`, which must be in the catalogue.
    fn location_of(&self, s: usize, name: &str) -> Location {
        let j = self.kind.catalogue.iter().position(|p| p.name == name).expect("a catalogue parameter");
        self.location(s, j)
    }

    /// Rejects an NA of species `s` where `use_of` (name → why the model reads it, or `None`)
    /// says the model reads it; warns about the others.
    fn check_missing(
        &self,
        s: usize,
        use_of: impl Fn(&str) -> Option<&'static str>,
        warnings: &mut Vec<String>,
    ) -> Result<(), InputError> {
        let mut unused = Vec::new();
        for (j, info) in self.kind.catalogue.iter().enumerate() {
            if !self.values[s][j].is_nan() {
                continue;
            }
            match use_of(info.name) {
                Some(why) => {
                    return Err(InputError::invalid(
                        self.location(s, j),
                        format!("the value is NA, but the model uses {} {why}; give a number", info.name),
                    ))
                }
                None => unused.push(info.name),
            }
        }
        if let (false, Some(source)) = (unused.is_empty(), &self.source) {
            warnings.push(format!(
                "{}: {} NA; the settings chosen do not use them in the simulation, but outputs computed from them \
                 will be NaN",
                Location::table(source).column(&self.species[s]),
                if unused.len() == 1 { format!("{} is", unused[0]) } else { format!("{} are", unused.join(", ")) }
            ));
        }
        Ok(())
    }
}

/// Checks the parameters and size-distribution coefficients of every species against the
/// settings: no NA where the model uses the value, and values for which the model would divide by
/// zero, take the logarithm of zero, or run a switch outside its range are rejected.
pub(crate) fn check(
    species: &[Species<f64>],
    parameters: &SpeciesValues,
    size_dist: &SpeciesValues,
    settings: &Settings,
    soil_class: i32,
    warnings: &mut Vec<String>,
) -> Result<(), InputError> {
    for (s, sp) in species.iter().enumerate() {
        let p = &sp.parameters;
        parameters.check_missing(s, |name| parameter_use(name, p, settings, soil_class), warnings)?;
        size_dist.check_missing(s, |_| settings.correct_bias.then_some("because correct_bias is 1"), warnings)?;
        check_values(p, settings, |name| parameters.location_of(s, name), warnings)?;
    }
    Ok(())
}

/// Why the model reads parameter `name` of a species with parameters `p` under `settings` on a
/// site of `soil_class`, as a phrase ("in every run", "because ..."), or `None` if it never does.
///
/// From the r3PG 0.1.7 Fortran core: a parameter counts as used when it enters the simulated
/// state or the outputs of the sub-models chosen. Under the 3-PGpjs light model, the crown
/// allometry (aK..., aHL...) only feeds the crown_width and crown_length outputs, so it counts as
/// unused there (the Solling vignette leaves it NA).
pub fn parameter_use(name: &str, p: &Parameters<f64>, s: &Settings, soil_class: i32) -> Option<&'static str> {
    let mix_light = s.light_model == SubModel::Mix;
    // `aV > 0` switches the volume allometry on; an NA, like 0, leaves it off.
    let volume_allometry = p.aV > 0.0;
    let when = |used: bool, why: &'static str| used.then_some(why);
    match name {
        "SWconst" => when(soil_class < 0, "because soil_class is -1"),
        "SWpower" => when(soil_class <= 0, "because soil_class is 0 or -1"),
        "fN0" => when(p.fNn != 0.0, "because fNn is not 0"),
        "MaxAge" | "rAge" => when(p.nAge != 0.0, "because nAge is not 0"),
        "gammaN0" | "ngammaN" => when(p.tgammaN != 0.0, "because tgammaN is not 0"),
        "gammaF0" => when(p.tgammaF * p.gammaF1 != 0.0, "because tgammaF * gammaF1 is not 0"),
        "SLA0" => when(p.tSLA != 0.0, "because tSLA is not 0"),
        "rhoMin" => when(p.tRho != 0.0, "because tRho is not 0"),
        "fracBB0" => when(!volume_allometry && p.tBB != 0.0, "because aV is not > 0 and tBB is not 0"),
        "fracBB1" | "tBB" => {
            when(!volume_allometry, "because aV is not > 0 (stem volume then comes from the branch and bark fraction)")
        }
        "aV" => None,
        "nVB" | "nVH" | "nVBH" => when(volume_allometry, "because aV > 0 (volume allometry)"),
        "fullCanAge" => when(!mix_light, "because light_model is 1 (3-PGpjs)"),
        "cVPD" | "crownshape" | "aHL" | "nHLB" | "nHLC" => when(mix_light, "because light_model is 2 (3-PGmix)"),
        "nHLL" | "nHLrh" => when(
            mix_light && s.height_model == HeightModel::Power,
            "because light_model is 2 (3-PGmix) and height_model is 1",
        ),
        "aK" | "nKB" | "nKH" | "nKC" | "nKrh" => when(mix_light, "because light_model is 2 (3-PGmix)")
            .or(when(s.calculate_d13c, "because calculate_d13c is 1 (canopy cover)")),
        "RGcGw" | "D13CTissueDif" | "aFracDiffu" | "bFracRubi" => when(s.calculate_d13c, "because calculate_d13c is 1"),
        _ => Some("in every run"),
    }
}

/// Value checks on parameters the model uses (NA was ruled out before); `at` locates a parameter.
fn check_values(
    p: &Parameters<f64>,
    s: &Settings,
    at: impl Fn(&str) -> Location,
    warnings: &mut Vec<String>,
) -> Result<(), InputError> {
    let fail = |name: &str, message: String| Err(InputError::invalid(at(name), message));

    if !(p.leafgrow == 0.0 && p.leaffall == 0.0) {
        for (name, v) in [("leafgrow", p.leafgrow), ("leaffall", p.leaffall)] {
            if !(1..=12).map(f64::from).any(|m| m == v) {
                return fail(
                    name,
                    format!(
                        "{name} is {v}; leafgrow and leaffall must both be 0 (evergreen) or both be months 1 to 12 \
                         (deciduous: leaves appear at the end of month leafgrow and fall at the start of month leaffall)"
                    ),
                );
            }
        }
        if p.leafgrow == p.leaffall {
            warnings.push(format!(
                "{}: leafgrow = leaffall = {}, so the species is never dormant (the same as 0, 0: evergreen)",
                at("leafgrow"),
                p.leafgrow
            ));
        }
    }
    if p.Tmin >= p.Topt {
        return fail(
            "Topt",
            format!(
                "Topt ({}) must be above Tmin ({}); the temperature modifier divides by Topt - Tmin",
                p.Topt, p.Tmin
            ),
        );
    }
    if p.Topt >= p.Tmax {
        return fail(
            "Tmax",
            format!(
                "Tmax ({}) must be above Topt ({}); the temperature modifier divides by Tmax - Topt",
                p.Tmax, p.Topt
            ),
        );
    }
    for (name, v) in [("pFS2", p.pFS2), ("pFS20", p.pFS20), ("aWS", p.aWS), ("nWS", p.nWS), ("pRn", p.pRn)] {
        if v <= 0.0 {
            return fail(
                name,
                format!("{name} is {v}; it must be > 0 (the model divides by it or takes its logarithm)", v = Num(v)),
            );
        }
    }
    if p.tgammaF * p.gammaF1 != 0.0 && p.gammaF0 <= 0.0 {
        return fail(
            "gammaF0",
            format!(
                "gammaF0 is {}; it must be > 0 when tgammaF and gammaF1 are not 0 (litterfall would be NaN)",
                p.gammaF0
            ),
        );
    }
    if p.fCalpha700 == 2.0 {
        return fail("fCalpha700", "fCalpha700 must not be 2: the CO2 modifier divides by 2 - fCalpha700".to_string());
    }
    if p.fCg700 == 0.5 {
        return fail("fCg700", "fCg700 must not be 0.5: the CO2 modifier divides by 2 fCg700 - 1".to_string());
    }
    if s.light_model == SubModel::Mix && ![1.0, 2.0, 3.0, 4.0].contains(&p.crownshape) {
        return fail(
            "crownshape",
            format!(
                "crownshape is {}; with light_model 2 (3-PGmix) it must be 1 (cone), 2 (ellipsoid), 3 (half-ellipsoid) \
                 or 4 (rectangular)",
                p.crownshape
            ),
        );
    }
    Ok(())
}
