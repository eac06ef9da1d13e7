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
    pub stems_n: R,
    pub basal_area: R,
    pub basal_area_prop: R,
    pub dbh: R,
    pub height: R,
    pub crown_length: R,
    pub crown_width: R,
    pub volume: R,
    pub volume_mai: R,
    pub volume_change: R,
    pub volume_cum: R,
    /// Volume at the last bookkeeping point (not an output).
    pub volume_old: R,
    // canopy
    pub layer_id: R,
    pub lai: R,
    pub lai_above: R,
    pub lai_sa_ratio: R,
    pub canopy_vol_frac: R,
    pub canopy_cover: R,
    pub lambda_v: R,
    pub lambda_h: R,
    pub aero_resist: R,
    pub vpd_sp: R,
    // stocks
    pub biom_stem: R,
    pub biom_root: R,
    pub biom_foliage: R,
    /// Mean stem mass per tree, kg.
    pub biom_tree: R,
    pub biom_loss_foliage: R,
    pub biom_loss_root: R,
    pub biom_incr_foliage: R,
    pub biom_incr_root: R,
    pub biom_incr_stem: R,
    pub biom_foliage_debt: R,
    // modifiers computed from the state
    pub f_vpd: R,
    pub f_sw: R,
    pub f_nutr: R,
    pub f_phys: R,
    // production
    pub gpp: R,
    /// NPP after the water-balance scaling, before the foliage debt (output `npp`).
    pub npp_f: R,
    pub apar: R,
    pub fi: R,
    pub alpha_c: R,
    pub epsilon_gpp: R,
    pub epsilon_npp: R,
    pub epsilon_biom_stem: R,
    pub npp_fract_stem: R,
    pub npp_fract_foliage: R,
    pub npp_fract_root: R,
    pub pfs: R,
    // water
    pub conduct_canopy: R,
    pub prcp_interc: R,
    pub prcp_interc_fract: R,
    pub wue: R,
    pub wue_transp: R,
    pub transp_veg: R,
    // mortality
    pub biom_tree_max: R,
    pub mort_thinn: R,
    pub mort_stress: R,
    /// Index (0-based) of the next thinning event, as a number so that it can differ by lane.
    pub thin_next: R,
    // δ13C
    pub gc_mol: R,
    pub gw_mol: R,
    pub d13c_new_ps: R,
    pub d13c_tissue: R,
    /// Intercellular CO2, mol/mol (output in ppm).
    pub inter_ci: R,
    // size distribution
    pub bias: Bias<R>,
}

/// Outputs of the size-distribution correction (r3PG's `bias_scale`).
#[derive(Debug, Clone, Copy)]
pub struct Bias<R> {
    pub d_scale: R,
    pub d_shape: R,
    pub d_location: R,
    pub ws_scale: R,
    pub ws_shape: R,
    pub ws_location: R,
    pub cv_dbh: R,
    pub cv_ws: R,
    pub ws_rel: R,
    pub pfs_rel: R,
    pub height_rel_bias: R,
    pub basal_area_rel: R,
    pub lcl_rel: R,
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
}

/// Stand-level water balance values of the current month.
#[derive(Debug, Clone, Copy)]
pub struct Water<R> {
    /// Available soil water at the end of the month, mm.
    pub asw: R,
    pub conduct_soil: R,
    pub evapotra_soil: R,
    pub prcp_runoff: R,
    /// Water added to keep ASW at its minimum (kept from the last month it happened).
    pub irrig_supl: R,
    pub evapo_transp: R,
    pub f_transp_scale: R,
    /// Pooled runoff (always 0 in r3PG 0.1.7).
    pub water_runoff_polled: R,
}

/// Age-dependent and climate-dependent values of one species in one month; they do not depend
/// on the state (r3PG precomputes them as tables).
#[derive(Debug, Clone, Copy)]
pub struct MonthTables<R> {
    /// Age (years) and the age one month earlier (same in month 1).
    pub age: f64,
    pub age_m: f64,
    pub sla: R,
    pub frac_bb: R,
    pub wood_density: R,
    pub gamma_n: R,
    pub gamma_f: R,
    pub f_age: R,
    pub f_tmp: R,
    pub f_tmp_gc: R,
    pub f_frost: R,
    pub f_calpha: R,
    pub f_cg: R,
}
