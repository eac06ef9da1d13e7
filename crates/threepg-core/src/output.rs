//! What the model hands out each month: a [`MonthView`] of the state, from which an
//! [`Observer`] takes what it needs (every variable of a few runs, or one variable at one month
//! of millions of runs), and [`FullOutput`], the observer that keeps all 106 variables as r3PG
//! does.

use crate::catalogue::{Var, N_OUTPUTS};
use crate::inputs::{Climate, YearMonth};
use crate::real::Real;
use crate::state::{Cohort, MonthTables, Water};

/// The climate of the month, as written to the output (group 1).
#[derive(Debug, Clone, Copy)]
pub struct ClimateRow<R> {
    /// Mean daily minimum temperature (°C).
    pub tmp_min: R,
    /// Mean daily maximum temperature (°C).
    pub tmp_max: R,
    /// Mean daily temperature (°C).
    pub tmp_ave: R,
    /// Frost days in the month.
    pub frost_days: R,
    /// Solar radiation (MJ m⁻² d⁻¹).
    pub solar_rad: R,
    /// Day length, s.
    pub day_length: R,
    /// Precipitation (mm/month).
    pub prcp: R,
    /// Mean daytime vapour pressure deficit (mbar).
    pub vpd_day: R,
    /// Atmospheric CO2 (ppm).
    pub co2: R,
    /// δ13C of atmospheric CO2 (‰).
    pub d13catm: R,
}

impl<R: Copy> ClimateRow<R> {
    /// Row `r` of `climate` (0 = the initial-state month), with the day length `day_length`
    /// (s) of its calendar month.
    #[inline(always)]
    pub fn of(climate: &Climate<R>, r: usize, day_length: R) -> Self {
        ClimateRow {
            tmp_min: climate.tmp_min[r],
            tmp_max: climate.tmp_max[r],
            tmp_ave: climate.tmp_ave[r],
            frost_days: climate.frost_days[r],
            solar_rad: climate.srad[r],
            day_length,
            prcp: climate.prcp[r],
            vpd_day: climate.vpd_day[r],
            co2: climate.co2[r],
            d13catm: climate.d13catm[r],
        }
    }
}

/// `MonthView::value` (one output variable, by name) and `MonthView::values` (all of them at
/// once, in the catalogue's order, without a branch per variable) from one table of
/// `variable => expression`, the expressions written with the names given for the species'
/// cohort, month tables, water balance, climate, bias corrections and the Weibull guard.
macro_rules! month_values {
    (|$c:ident, $t:ident, $w:ident, $cl:ident, $b:ident, $undefined:ident| { $($var:ident => $e:expr,)* }) => {
        /// The value of output variable `v` of species `s`.
        pub fn value(&self, s: usize, v: Var) -> R {
            let ($c, $t, $w, $cl) = (&self.cohorts[s], &self.tables[s], self.water, &self.climate);
            let $b = &$c.bias;
            let $undefined = |x: R| if self.weibull_defined { x } else { R::cst(f64::NAN) };
            match v {
                $(Var::$var => $e,)*
            }
        }

        /// The value of every output variable of species `s`, indexed by [`Var`] (the order of
        /// [`Var::ALL`]).
        pub fn values(&self, s: usize) -> [R; N_OUTPUTS] {
            let ($c, $t, $w, $cl) = (&self.cohorts[s], &self.tables[s], self.water, &self.climate);
            let $b = &$c.bias;
            let $undefined = |x: R| if self.weibull_defined { x } else { R::cst(f64::NAN) };
            let mut out = [R::cst(0.0); N_OUTPUTS];
            $(out[Var::$var as usize] = $e;)*
            out
        }
    };
}

/// The state at the end of one month (row 1 = the initial state).
#[derive(Debug, Clone, Copy)]
pub struct MonthView<'a, R> {
    /// Output row, 0-based (0 = initial state).
    pub index: usize,
    /// Calendar month of the row.
    pub date: YearMonth,
    /// State of every species/cohort.
    pub cohorts: &'a [Cohort<R>],
    /// Age- and climate-dependent values of every species/cohort.
    pub tables: &'a [MonthTables<R>],
    /// Stand-level water balance.
    pub water: &'a Water<R>,
    /// Climate of the month.
    pub climate: &'a ClimateRow<R>,
    /// Whether the Weibull outputs (Dweibullscale … CVwsDistribution) were computed; r3PG
    /// leaves them undefined without the bias correction, and so they are NaN here.
    pub weibull_defined: bool,
}

impl<R: Real> MonthView<'_, R> {
    /// Number of species/cohorts.
    pub fn n_species(&self) -> usize {
        self.cohorts.len()
    }

    /// Whether r3PG masks (writes NA for) species `s` in this month: not planted yet
    /// (age < 0) or without trees.
    pub fn masked(&self, s: usize) -> R::Mask {
        let age_negative = R::cst(self.tables[s].age).lt(R::cst(0.0));
        let no_trees = self.cohorts[s].stems_n.le(R::cst(0.0));
        no_trees | age_negative
    }

    month_values! {
        |c, t, w, cl, b, undefined| {
                tmp_min => cl.tmp_min,
                tmp_max => cl.tmp_max,
                tmp_ave => cl.tmp_ave,
                frost_days => cl.frost_days,
                solar_rad => cl.solar_rad,
                day_length => cl.day_length,
                prcp => cl.prcp,
                vpd_day => cl.vpd_day,
                co2 => cl.co2,
                delta13c => cl.d13catm,
                age => R::cst(t.age),
                stems_n => c.stems_n,
                basal_area => c.basal_area,
                basal_area_prop => c.basal_area_prop,
                dbh => c.dbh,
                height => c.height,
                height_rel => b.height_rel,
                crown_length => c.crown_length,
                crown_width => c.crown_width,
                volume => c.volume,
                volume_mai => c.volume_mai,
                volume_change => c.volume_change,
                volume_cum => c.volume_cum,
                layer_id => c.layer_id,
                sla => t.sla,
                lai => c.lai,
                lai_above => c.lai_above,
                lai_sa_ratio => c.lai_sa_ratio,
                canopy_vol_frac => c.canopy_vol_frac,
                canopy_cover => c.canopy_cover,
                lambda_v => c.lambda_v,
                lambda_h => c.lambda_h,
                aero_resist => c.aero_resist,
                vpd_sp => c.vpd_sp,
                biom_stem => c.biom_stem,
                biom_root => c.biom_root,
                biom_foliage => c.biom_foliage,
                biom_tree => c.biom_tree,
                wood_density => t.wood_density,
                fracBB => t.frac_bb,
                biom_loss_foliage => c.biom_loss_foliage,
                biom_loss_root => c.biom_loss_root,
                biom_incr_foliage => c.biom_incr_foliage,
                biom_incr_root => c.biom_incr_root,
                biom_incr_stem => c.biom_incr_stem,
                f_age => t.f_age,
                f_vpd => c.f_vpd,
                f_tmp => t.f_tmp,
                f_tmp_gc => t.f_tmp_gc,
                f_frost => t.f_frost,
                f_sw => c.f_sw,
                f_nutr => c.f_nutr,
                f_calpha => t.f_calpha,
                f_cg => t.f_cg,
                f_phys => c.f_phys,
                gammaF => t.gamma_f,
                f_transp_scale => w.f_transp_scale,
                gpp => c.gpp,
                npp => c.npp_f,
                apar => c.apar,
                fi => c.fi,
                alpha_c => c.alpha_c,
                epsilon_gpp => c.epsilon_gpp,
                epsilon_npp => c.epsilon_npp,
                epsilon_biom_stem => c.epsilon_biom_stem,
                npp_fract_stem => c.npp_fract_stem,
                npp_fract_foliage => c.npp_fract_foliage,
                npp_fract_root => c.npp_fract_root,
                pFS => c.pfs,
                biom_foliage_debt => c.biom_foliage_debt,
                conduct_canopy => c.conduct_canopy,
                conduct_soil => w.conduct_soil,
                evapotra_soil => w.evapotra_soil,
                prcp_interc => c.prcp_interc,
                prcp_interc_fract => c.prcp_interc_fract,
                prcp_runoff => w.prcp_runoff,
                irrig_supl => w.irrig_supl,
                wue => c.wue,
                wue_transp => c.wue_transp,
                evapo_transp => w.evapo_transp,
                transp_veg => c.transp_veg,
                asw => w.asw,
                water_runoff_polled => w.water_runoff_polled,
                biom_tree_max => c.biom_tree_max,
                gammaN => t.gamma_n,
                mort_thinn => c.mort_thinn,
                mort_stress => c.mort_stress,
                Gc_mol => c.gc_mol,
                Gw_mol => c.gw_mol,
                D13CNewPS => c.d13c_new_ps,
                D13CTissue => c.d13c_tissue,
                InterCi => c.inter_ci * R::cst(1000000.0),
                Dweibullscale => undefined(b.d_scale),
                Dweibullshape => undefined(b.d_shape),
                Dweibulllocation => undefined(b.d_location),
                wsweibullscale => undefined(b.ws_scale),
                wsweibullshape => undefined(b.ws_shape),
                wsweibulllocation => undefined(b.ws_location),
                CVdbhDistribution => undefined(b.cv_dbh),
                CVwsDistribution => undefined(b.cv_ws),
                wsrelBias => b.ws_rel,
                DrelBiaspFS => b.pfs_rel,
                DrelBiasheight => b.height_rel_bias,
                DrelBiasBasArea => b.basal_area_rel,
                DrelBiasLCL => b.lcl_rel,
                DrelBiasCrowndiameter => b.crown_rel,
        }
    }
}

/// Receives the state at the end of every month of a run.
pub trait Observer<R: Real> {
    /// Called once per output row with the state at the end of that month.
    fn month(&mut self, view: &MonthView<'_, R>);

    /// Whether this observer reads `var` in any month of the run (asked once, before the first
    /// month; default: every variable). Quantities that only outputs report, and that nothing in
    /// the model reads, are computed only where an observer reads them: the volume bookkeeping
    /// (`volume`, `volume_mai`, `volume_change`, `volume_cum`), the light-use efficiencies
    /// (`epsilon_gpp`, `epsilon_npp`, `epsilon_biom_stem`) and the water-use efficiencies
    /// (`wue`, `wue_transp`). Every other variable is the same whatever this answers; a
    /// variable declared unread has an unspecified value.
    fn reads(&self, var: Var) -> bool {
        let _ = var;
        true
    }
}

/// Every output variable of every species in every month, as r3PG's output array
/// (`f64` runs). Masked cells (not planted yet or no trees) are `None` through [`Self::get`].
#[derive(Debug, Clone, Default)]
pub struct FullOutput {
    /// Number of species/cohorts.
    pub n_species: usize,
    /// Calendar month of every output row.
    pub dates: Vec<YearMonth>,
    /// `[month][species][variable]`, flattened.
    values: Vec<f64>,
    masked: Vec<bool>,
}

impl FullOutput {
    /// An empty output, to be filled by a run.
    pub fn new() -> Self {
        Self::default()
    }

    /// An empty output with room for `n_months` rows (with the initial state: `Inputs::n_months`)
    /// of `n_species` species, so that a run fills it without growing it.
    pub fn with_capacity(n_months: usize, n_species: usize) -> Self {
        FullOutput {
            n_species,
            dates: Vec::with_capacity(n_months),
            values: Vec::with_capacity(n_months * n_species * N_OUTPUTS),
            masked: Vec::with_capacity(n_months * n_species),
        }
    }

    /// Number of months (rows), including the initial state.
    pub fn n_months(&self) -> usize {
        self.dates.len()
    }

    /// The value of `v` for species `s` in month row `m` (0 = initial state); `None` where r3PG
    /// writes NA because the cohort is not planted yet or has no trees.
    pub fn get(&self, m: usize, s: usize, v: Var) -> Option<f64> {
        let cell = m * self.n_species + s;
        if self.masked[cell] {
            None
        } else {
            Some(self.values[cell * N_OUTPUTS + v as usize])
        }
    }

    /// The value of every output variable of species `s` in month row `m`, indexed by
    /// [`Var`]; `None` where masked (as [`Self::get`]).
    pub fn row(&self, m: usize, s: usize) -> Option<&[f64]> {
        let cell = m * self.n_species + s;
        (!self.masked[cell]).then(|| &self.values[cell * N_OUTPUTS..(cell + 1) * N_OUTPUTS])
    }
}

impl FullOutput {
    /// Starts the row of month `date` with `n_species` species, whose cells follow by
    /// [`Self::push_species`] (for observers that fill the outputs of one run from another
    /// number type, such as one lane of a batch).
    pub fn push_month(&mut self, date: YearMonth, n_species: usize) {
        self.n_species = n_species;
        self.dates.push(date);
    }

    /// Appends the next species' cell of the current month: whether it is masked, and the value
    /// of every output variable in the order of [`Var::ALL`].
    pub fn push_species(&mut self, masked: bool, values: impl IntoIterator<Item = f64>) {
        self.masked.push(masked);
        self.values.extend(values);
    }
}

impl Observer<f64> for FullOutput {
    fn month(&mut self, view: &MonthView<'_, f64>) {
        self.push_month(view.date, view.n_species());
        for s in 0..view.n_species() {
            self.push_species(view.masked(s), view.values(s));
        }
    }
}
