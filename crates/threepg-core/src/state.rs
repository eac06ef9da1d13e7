//! The state of a stand: what r3PG carries from month to month, and the per-month values it
//! writes out. One [`Cohort`] per species or cohort, plus stand-level water values.

use crate::real::Real;

/// Everything the model knows about one species/cohort in the current month.
///
/// Units: stocks t DM/ha, stems trees/ha, dbh cm, height and crown sizes m, volume m³/ha,
/// water mm/month, conductances m/s, radiation MJ m⁻² month⁻¹.
#[derive(Debug, Clone, Copy)]
pub struct Cohort<R> {
    // stand
    /// Living stems (trees/ha).
    pub stems_n: R,
    /// Stand basal area of the cohort (m²/ha).
    pub basal_area: R,
    /// Share of the stand's total basal area (fraction, BA/ΣBA).
    pub basal_area_prop: R,
    /// Mean diameter at breast height (cm).
    pub dbh: R,
    /// Mean tree height (m).
    pub height: R,
    /// Mean live-crown length (m).
    pub crown_length: R,
    /// Mean crown width (m).
    pub crown_width: R,
    /// Standing stem volume (m³/ha).
    pub volume: R,
    /// Mean annual volume increment: cumulative volume over age (m³/ha/yr).
    pub volume_mai: R,
    /// Change of stem volume in the month (m³/ha).
    pub volume_change: R,
    /// Cumulative volume production: standing, thinned and died (m³/ha).
    pub volume_cum: R,
    /// Volume at the last bookkeeping point (not an output).
    pub volume_old: R,
    // canopy
    /// Canopy layer of the cohort, 1 = top (3-PGmix light model).
    pub layer_id: R,
    /// Leaf area index (m²/m²).
    pub lai: R,
    /// Leaf area index of the foliage above this cohort's crowns (m²/m²).
    pub lai_above: R,
    /// Leaf area of a mean tree over its crown surface area (dimensionless).
    pub lai_sa_ratio: R,
    /// Fraction of the canopy layer's volume filled by crowns.
    pub canopy_vol_frac: R,
    /// Fraction of the ground under crowns (0..1).
    pub canopy_cover: R,
    /// Vertical canopy-structure factor λv of the 3-PGmix light model.
    pub lambda_v: R,
    /// Horizontal canopy-structure factor λh of the 3-PGmix light model.
    pub lambda_h: R,
    /// Aerodynamic resistance of the canopy to vapour transfer (s/m).
    pub aero_resist: R,
    /// Vapour pressure deficit at the cohort's crown (mbar).
    pub vpd_sp: R,
    // stocks
    /// Stem biomass, branches and bark included (t DM/ha).
    pub biom_stem: R,
    /// Root biomass (t DM/ha).
    pub biom_root: R,
    /// Foliage biomass (t DM/ha).
    pub biom_foliage: R,
    /// Mean stem mass per tree, kg.
    pub biom_tree: R,
    /// Foliage litterfall in the month (t DM/ha).
    pub biom_loss_foliage: R,
    /// Root turnover in the month (t DM/ha).
    pub biom_loss_root: R,
    /// Foliage growth in the month (t DM/ha).
    pub biom_incr_foliage: R,
    /// Root growth in the month (t DM/ha).
    pub biom_incr_root: R,
    /// Stem growth in the month (t DM/ha).
    pub biom_incr_stem: R,
    /// Foliage still to be rebuilt from NPP after leaf-out, deciduous species (t DM/ha).
    pub biom_foliage_debt: R,
    // modifiers computed from the state
    /// Vapour pressure deficit growth modifier (0..1).
    pub f_vpd: R,
    /// Soil water growth modifier (0..1).
    pub f_sw: R,
    /// Site fertility (nutrition) growth modifier (0..1).
    pub f_nutr: R,
    /// Physiological modifier of conductance and quantum efficiency: VPD, soil water and age combined (0..1).
    pub f_phys: R,
    // production
    /// Gross primary production in the month (t DM/ha).
    pub gpp: R,
    /// NPP after the water-balance scaling, before the foliage debt (output `npp`).
    pub npp_f: R,
    /// Absorbed photosynthetically active radiation (MJ m⁻² month⁻¹).
    pub apar: R,
    /// Fraction of the incident PAR absorbed by this cohort.
    pub fi: R,
    /// Canopy quantum efficiency after the modifiers (mol C/mol PAR).
    pub alpha_c: R,
    /// Light-use efficiency of GPP: GPP per absorbed PAR (g DM/MJ).
    pub epsilon_gpp: R,
    /// Light-use efficiency of NPP: NPP per absorbed PAR (g DM/MJ).
    pub epsilon_npp: R,
    /// Stem growth per absorbed PAR (g DM/MJ).
    pub epsilon_biom_stem: R,
    /// Fraction of NPP allocated to stems.
    pub npp_fract_stem: R,
    /// Fraction of NPP allocated to foliage.
    pub npp_fract_foliage: R,
    /// Fraction of NPP allocated to roots.
    pub npp_fract_root: R,
    /// Foliage:stem partitioning ratio pFS (dimensionless).
    pub pfs: R,
    // water
    /// Canopy conductance (m/s).
    pub conduct_canopy: R,
    /// Rain intercepted by the canopy and evaporated (mm/month).
    pub prcp_interc: R,
    /// Fraction of rainfall intercepted by the canopy.
    pub prcp_interc_fract: R,
    /// Water-use efficiency: NPP per evapotranspiration, single-species stands only (g DM/mm).
    pub wue: R,
    /// Water-use efficiency of transpiration: NPP per transpired water (g DM/mm).
    pub wue_transp: R,
    /// Canopy transpiration (mm/month).
    pub transp_veg: R,
    // mortality
    /// Self-thinning limit of mean stem mass per tree at the current stocking (kg/tree).
    pub biom_tree_max: R,
    /// Stems lost to self-thinning in the month (trees/ha).
    pub mort_thinn: R,
    /// Stems lost to background (age/stress) mortality in the month (trees/ha).
    pub mort_stress: R,
    /// Index (0-based) of the next thinning event, as a number so that it can differ by lane.
    pub thin_next: R,
    // δ13C
    /// Canopy conductance for CO2, molar (mol m⁻² s⁻¹).
    pub gc_mol: R,
    /// Canopy conductance for water vapour, molar (mol m⁻² s⁻¹).
    pub gw_mol: R,
    /// δ13C of new photosynthate (‰).
    pub d13c_new_ps: R,
    /// δ13C of tissue such as stem wood (‰).
    pub d13c_tissue: R,
    /// Intercellular CO2, mol/mol (output in ppm).
    pub inter_ci: R,
    // size distribution
    /// Size-distribution (Weibull) parameters and bias corrections of the cohort.
    pub bias: Bias<R>,
}

/// Outputs of the size-distribution correction (r3PG's `bias_scale`).
#[derive(Debug, Clone, Copy)]
pub struct Bias<R> {
    /// Scale of the Weibull distribution of DBH (cm).
    pub d_scale: R,
    /// Shape of the Weibull distribution of DBH (dimensionless).
    pub d_shape: R,
    /// Location of the Weibull distribution of DBH (cm).
    pub d_location: R,
    /// Scale of the Weibull distribution of stem mass per tree (kg/tree).
    pub ws_scale: R,
    /// Shape of the Weibull distribution of stem mass per tree (dimensionless).
    pub ws_shape: R,
    /// Location of the Weibull distribution of stem mass per tree (kg/tree).
    pub ws_location: R,
    /// Coefficient of variation of DBH (fraction).
    pub cv_dbh: R,
    /// Coefficient of variation of stem mass per tree (fraction).
    pub cv_ws: R,
    /// Relative bias of DBH derived from the mean stem mass (fraction).
    pub ws_rel: R,
    /// Relative bias of pFS derived from the mean DBH (fraction).
    pub pfs_rel: R,
    /// Relative bias of mean height derived from the mean DBH (fraction).
    pub height_rel_bias: R,
    /// Relative bias of mean basal area per tree derived from the mean DBH (fraction).
    pub basal_area_rel: R,
    /// Relative bias of live-crown length derived from the mean DBH (fraction).
    pub lcl_rel: R,
    /// Relative bias of crown width derived from the mean DBH (fraction).
    pub crown_rel: R,
    /// Height relative to the stems-weighted mean height (output `height_rel`).
    pub height_rel: R,
}

impl<R: Real> Bias<R> {
    fn zero() -> Self {
        Self::splat(R::cst(0.0))
    }

    fn splat(x: R) -> Self {
        Bias {
            d_scale: x,
            d_shape: x,
            d_location: x,
            ws_scale: x,
            ws_shape: x,
            ws_location: x,
            cv_dbh: x,
            cv_ws: x,
            ws_rel: x,
            pfs_rel: x,
            height_rel_bias: x,
            basal_area_rel: x,
            lcl_rel: x,
            crown_rel: x,
            height_rel: x,
        }
    }

    /// `f(a.field, b.field)` for every field. One struct literal: a field added to [`Bias`] and
    /// not here does not compile, so every field-wise operation built on this covers it.
    fn zip_with(a: &Self, b: &Self, f: impl Fn(R, R) -> R) -> Self {
        Bias {
            d_scale: f(a.d_scale, b.d_scale),
            d_shape: f(a.d_shape, b.d_shape),
            d_location: f(a.d_location, b.d_location),
            ws_scale: f(a.ws_scale, b.ws_scale),
            ws_shape: f(a.ws_shape, b.ws_shape),
            ws_location: f(a.ws_location, b.ws_location),
            cv_dbh: f(a.cv_dbh, b.cv_dbh),
            cv_ws: f(a.cv_ws, b.cv_ws),
            ws_rel: f(a.ws_rel, b.ws_rel),
            pfs_rel: f(a.pfs_rel, b.pfs_rel),
            height_rel_bias: f(a.height_rel_bias, b.height_rel_bias),
            basal_area_rel: f(a.basal_area_rel, b.basal_area_rel),
            lcl_rel: f(a.lcl_rel, b.lcl_rel),
            crown_rel: f(a.crown_rel, b.crown_rel),
            height_rel: f(a.height_rel, b.height_rel),
        }
    }

    /// Lane-wise `if m { a } else { b }` of the whole struct.
    pub fn select(m: R::Mask, a: &Self, b: &Self) -> Self {
        Self::zip_with(a, b, |x, y| R::select(m, x, y))
    }

    /// Calls `f` on every number, in declaration order.
    pub fn for_each_mut(&mut self, f: &mut impl FnMut(&mut R)) {
        f(&mut self.d_scale);
        f(&mut self.d_shape);
        f(&mut self.d_location);
        f(&mut self.ws_scale);
        f(&mut self.ws_shape);
        f(&mut self.ws_location);
        f(&mut self.cv_dbh);
        f(&mut self.cv_ws);
        f(&mut self.ws_rel);
        f(&mut self.pfs_rel);
        f(&mut self.height_rel_bias);
        f(&mut self.basal_area_rel);
        f(&mut self.lcl_rel);
        f(&mut self.crown_rel);
        f(&mut self.height_rel);
    }
}

impl<R: Real> Cohort<R> {
    /// All zero, as r3PG initialises its arrays.
    pub fn zero() -> Self {
        let z = R::cst(0.0);
        Cohort {
            stems_n: z,
            basal_area: z,
            basal_area_prop: z,
            dbh: z,
            height: z,
            crown_length: z,
            crown_width: z,
            volume: z,
            volume_mai: z,
            volume_change: z,
            volume_cum: z,
            volume_old: z,
            layer_id: z,
            lai: z,
            lai_above: z,
            lai_sa_ratio: z,
            canopy_vol_frac: z,
            canopy_cover: z,
            lambda_v: z,
            lambda_h: z,
            aero_resist: z,
            vpd_sp: z,
            biom_stem: z,
            biom_root: z,
            biom_foliage: z,
            biom_tree: z,
            biom_loss_foliage: z,
            biom_loss_root: z,
            biom_incr_foliage: z,
            biom_incr_root: z,
            biom_incr_stem: z,
            biom_foliage_debt: z,
            f_vpd: z,
            f_sw: z,
            f_nutr: z,
            f_phys: z,
            gpp: z,
            npp_f: z,
            apar: z,
            fi: z,
            alpha_c: z,
            epsilon_gpp: z,
            epsilon_npp: z,
            epsilon_biom_stem: z,
            npp_fract_stem: z,
            npp_fract_foliage: z,
            npp_fract_root: z,
            pfs: z,
            conduct_canopy: z,
            prcp_interc: z,
            prcp_interc_fract: z,
            wue: z,
            wue_transp: z,
            transp_veg: z,
            biom_tree_max: z,
            mort_thinn: z,
            mort_stress: z,
            thin_next: z,
            gc_mol: z,
            gw_mol: z,
            d13c_new_ps: z,
            d13c_tissue: z,
            inter_ci: z,
            bias: Bias::zero(),
        }
    }

    /// Calls `f` on every number of the cohort (its bias corrections last), in declaration
    /// order: what a month hands to the next, for code generators that trace one month step.
    pub fn for_each_mut(&mut self, f: &mut impl FnMut(&mut R)) {
        f(&mut self.stems_n);
        f(&mut self.basal_area);
        f(&mut self.basal_area_prop);
        f(&mut self.dbh);
        f(&mut self.height);
        f(&mut self.crown_length);
        f(&mut self.crown_width);
        f(&mut self.volume);
        f(&mut self.volume_mai);
        f(&mut self.volume_change);
        f(&mut self.volume_cum);
        f(&mut self.volume_old);
        f(&mut self.layer_id);
        f(&mut self.lai);
        f(&mut self.lai_above);
        f(&mut self.lai_sa_ratio);
        f(&mut self.canopy_vol_frac);
        f(&mut self.canopy_cover);
        f(&mut self.lambda_v);
        f(&mut self.lambda_h);
        f(&mut self.aero_resist);
        f(&mut self.vpd_sp);
        f(&mut self.biom_stem);
        f(&mut self.biom_root);
        f(&mut self.biom_foliage);
        f(&mut self.biom_tree);
        f(&mut self.biom_loss_foliage);
        f(&mut self.biom_loss_root);
        f(&mut self.biom_incr_foliage);
        f(&mut self.biom_incr_root);
        f(&mut self.biom_incr_stem);
        f(&mut self.biom_foliage_debt);
        f(&mut self.f_vpd);
        f(&mut self.f_sw);
        f(&mut self.f_nutr);
        f(&mut self.f_phys);
        f(&mut self.gpp);
        f(&mut self.npp_f);
        f(&mut self.apar);
        f(&mut self.fi);
        f(&mut self.alpha_c);
        f(&mut self.epsilon_gpp);
        f(&mut self.epsilon_npp);
        f(&mut self.epsilon_biom_stem);
        f(&mut self.npp_fract_stem);
        f(&mut self.npp_fract_foliage);
        f(&mut self.npp_fract_root);
        f(&mut self.pfs);
        f(&mut self.conduct_canopy);
        f(&mut self.prcp_interc);
        f(&mut self.prcp_interc_fract);
        f(&mut self.wue);
        f(&mut self.wue_transp);
        f(&mut self.transp_veg);
        f(&mut self.biom_tree_max);
        f(&mut self.mort_thinn);
        f(&mut self.mort_stress);
        f(&mut self.thin_next);
        f(&mut self.gc_mol);
        f(&mut self.gw_mol);
        f(&mut self.d13c_new_ps);
        f(&mut self.d13c_tissue);
        f(&mut self.inter_ci);
        self.bias.for_each_mut(f);
    }
}

/// Stand-level water balance values of the current month.
#[derive(Debug, Clone, Copy)]
pub struct Water<R> {
    /// Available soil water at the end of the month, mm.
    pub asw: R,
    /// Soil surface conductance (m/s; 3-PGmix transpiration model).
    pub conduct_soil: R,
    /// Soil evaporation (mm/month).
    pub evapotra_soil: R,
    /// Runoff and drainage: water above the maximum ASW (mm/month).
    pub prcp_runoff: R,
    /// Water added to keep ASW at its minimum (kept from the last month it happened).
    pub irrig_supl: R,
    /// Evapotranspiration: transpiration, interception and soil evaporation (mm/month).
    pub evapo_transp: R,
    /// Factor scaling transpiration down when soil water cannot meet demand (0..1).
    pub f_transp_scale: R,
    /// Pooled runoff (always 0 in r3PG 0.1.7).
    pub water_runoff_polled: R,
}

impl<R> Water<R> {
    /// Calls `f` on every number, in declaration order.
    pub fn for_each_mut(&mut self, f: &mut impl FnMut(&mut R)) {
        f(&mut self.asw);
        f(&mut self.conduct_soil);
        f(&mut self.evapotra_soil);
        f(&mut self.prcp_runoff);
        f(&mut self.irrig_supl);
        f(&mut self.evapo_transp);
        f(&mut self.f_transp_scale);
        f(&mut self.water_runoff_polled);
    }
}

/// Age-dependent and climate-dependent values of one species in one month; they do not depend
/// on the state (r3PG precomputes them as tables).
#[derive(Debug, Clone, Copy)]
pub struct MonthTables<R> {
    /// Age (years) and the age one month earlier (same in month 1).
    pub age: f64,
    /// Age one month earlier, years.
    pub age_m: f64,
    /// Specific leaf area (m²/kg).
    pub sla: R,
    /// Fraction of stem biomass in branches and bark.
    pub frac_bb: R,
    /// Wood basic density (t DM/m³).
    pub wood_density: R,
    /// Background mortality rate of stems (%/year).
    pub gamma_n: R,
    /// Foliage litterfall rate (1/month).
    pub gamma_f: R,
    /// Age growth modifier (0..1).
    pub f_age: R,
    /// Temperature growth modifier (0..1).
    pub f_tmp: R,
    /// Temperature modifier of canopy conductance (1 unless 3-PGmix phys_model).
    pub f_tmp_gc: R,
    /// Frost growth modifier (0..1).
    pub f_frost: R,
    /// CO2 modifier of canopy quantum efficiency (dimensionless).
    pub f_calpha: R,
    /// CO2 modifier of canopy conductance (dimensionless).
    pub f_cg: R,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every number of a struct made only of `f64`s, visited once: the visit's distinct
    /// addresses fill the struct.
    fn visits_every_number<T>(value: &mut T, visit: impl FnOnce(&mut T, &mut dyn FnMut(&mut f64))) {
        let mut seen = std::collections::BTreeSet::new();
        visit(value, &mut |x| {
            seen.insert(x as *mut f64 as usize);
        });
        assert_eq!(seen.len() * 8, std::mem::size_of::<T>(), "{}", std::any::type_name::<T>());
    }

    #[test]
    fn for_each_mut_visits_every_carried_number() {
        visits_every_number(&mut Cohort::<f64>::zero(), |c, f| c.for_each_mut(&mut |x| f(x)));
        visits_every_number(&mut Bias::<f64>::zero(), |c, f| c.for_each_mut(&mut |x| f(x)));
        let z = 0.0;
        let mut w = Water {
            asw: z,
            conduct_soil: z,
            evapotra_soil: z,
            prcp_runoff: z,
            irrig_supl: z,
            evapo_transp: z,
            f_transp_scale: z,
            water_runoff_polled: z,
        };
        visits_every_number(&mut w, |c, f| c.for_each_mut(&mut |x| f(x)));
    }
}
