// Catalogue data for the 3-PG species parameters, size-distribution coefficients and output variables.
//
// Names, default values, units and the output group/slot numbering are the published 3-PG / r3PG
// (0.1.7) figures, given in r3PG's order. The one-line descriptions are our own wording.

species_parameters! {
    // Biomass partitioning and turnover
    pFS2 = 1.0, "-", "Ratio of foliage to stem allocation for a tree with a 2 cm stem diameter";
    pFS20 = 0.15, "-", "Ratio of foliage to stem allocation for a tree with a 20 cm stem diameter";
    aWS = 0.095, "-", "Multiplier in the power law linking single-tree stem mass (kg) to DBH (cm)";
    nWS = 2.4, "-", "Exponent of DBH in the power law that gives single-tree stem mass";
    pRx = 0.8, "-", "Largest share of NPP that can go to roots, reached under poor growing conditions";
    pRn = 0.25, "-", "Smallest share of NPP that goes to roots, reached under ideal growing conditions";
    gammaF1 = 0.027, "1/month", "Monthly foliage turnover (litterfall) rate reached in old stands";
    gammaF0 = 0.001, "1/month", "Monthly foliage turnover (litterfall) rate of a newly established stand";
    tgammaF = 12.0, "months", "Stand age, in months, at which litterfall is halfway between its young and old rates";
    gammaR = 0.015, "1/month", "Fraction of root biomass that turns over each month";
    leafgrow = 0.0, "month", "For deciduous species, calendar month at whose end the new foliage appears (0 = evergreen)";
    leaffall = 0.0, "month", "For deciduous species, calendar month at whose start all foliage is shed (0 = evergreen)";
    // NPP and conductance modifiers
    Tmin = 8.5, "deg. C", "Air temperature below which the temperature modifier is zero and growth stops";
    Topt = 16.0, "deg. C", "Air temperature at which the temperature modifier reaches its maximum of one";
    Tmax = 40.0, "deg. C", "Air temperature above which the temperature modifier is zero and growth stops";
    kF = 0.0, "days", "Number of days of production forgone for each frost day in the month";
    SWconst = 0.7, "-", "Soil moisture deficit ratio at which the soil water modifier equals one half";
    SWpower = 9.0, "-", "Exponent controlling how sharply the soil water modifier drops as the soil dries";
    fCalpha700 = 1.4, "-", "Factor by which quantum efficiency rises when atmospheric CO2 doubles to 700 ppm";
    fCg700 = 0.7, "-", "Factor by which canopy conductance changes when atmospheric CO2 reaches 700 ppm";
    m0 = 0.0, "-", "Value of the root-allocation fertility term m on the least fertile site (FR = 0)";
    fN0 = 1.0, "-", "Value of the nutrition modifier on the least fertile site (FR = 0)";
    fNn = 0.0, "-", "Exponent of (1 - FR) in the nutrition modifier; zero switches the modifier off";
    MaxAge = 50.0, "years", "Stand age, in years, used to scale age in the age-related growth decline";
    nAge = 4.0, "-", "Exponent of relative age in the age modifier; zero disables the age effect";
    rAge = 0.95, "-", "Relative age (age / MaxAge) at which the age modifier has fallen to one half";
    // Stem mortality and self-thinning
    gammaN1 = 0.0, "%/year", "Annual background stem mortality rate, in percent, for mature stands";
    gammaN0 = 0.0, "%/year", "Annual background stem mortality rate, in percent, for seedlings at age zero";
    tgammaN = 0.0, "years", "Stand age, in years, at which background mortality is midway between its two rates";
    ngammaN = 1.0, "-", "Shape exponent of the age curve for background stem mortality";
    wSx1000 = 300.0, "kg/tree", "Largest mean stem mass per tree (kg) a stand can carry at 1000 stems per hectare";
    thinPower = 1.5, "-", "Exponent of stocking in the self-thinning limit on mean stem mass";
    mF = 0.0, "-", "Share of an average tree's foliage mass removed with each tree that dies";
    mR = 0.2, "-", "Share of an average tree's root mass removed with each tree that dies";
    mS = 0.2, "-", "Share of an average tree's stem mass removed with each tree that dies";
    // Canopy structure and processes
    SLA0 = 11.0, "m2/kg", "Leaf area per unit foliage dry mass in very young stands";
    SLA1 = 4.0, "m2/kg", "Leaf area per unit foliage dry mass once the stand is mature";
    tSLA = 2.5, "years", "Stand age, in years, at which specific leaf area is midway between SLA0 and SLA1";
    k = 0.5, "-", "Beer's-law light extinction coefficient of the canopy for PAR";
    fullCanAge = 3.0, "years", "Stand age, in years, by which the canopy has closed and fully covers the ground";
    MaxIntcptn = 0.15, "-", "Largest fraction of incoming rain that the canopy can intercept and re-evaporate";
    LAImaxIntcptn = 0.0, "-", "Leaf area index at which canopy rain interception reaches its maximum";
    cVPD = 5.0, "-", "Leaf area index above a crown that halves the vapour pressure deficit it experiences";
    alphaCx = 0.06, "molC/molPAR", "Highest canopy quantum efficiency, in mol C fixed per mol PAR absorbed";
    Y = 0.47, "-", "Fixed ratio of net to gross primary production (one minus the respiration share)";
    MinCond = 0.0, "m/s", "Canopy conductance when leaf area index is zero";
    MaxCond = 0.02, "m/s", "Highest canopy conductance, reached once leaf area index is large enough";
    LAIgcx = 3.33, "-", "Leaf area index at and above which canopy conductance reaches its maximum";
    CoeffCond = 0.05, "1/mBar", "Rate at which stomatal conductance declines as vapour pressure deficit rises";
    BLcond = 0.2, "m/s", "Aerodynamic (boundary layer) conductance of the canopy";
    // Carbon isotope discrimination
    RGcGw = 0.66, "-", "How fast CO2 diffuses through air relative to water vapour (converts gw to gc)";
    D13CTissueDif = 2.0, "per mil", "Offset in delta13C between the modelled tissue and freshly made photosynthate";
    aFracDiffu = 4.4, "per mil", "Discrimination against 13C while CO2 diffuses through the stomata";
    bFracRubi = 27.0, "per mil", "Discrimination against 13C during carboxylation by the Rubisco enzyme";
    // Wood and stand properties
    fracBB0 = 0.75, "-", "Share of stem biomass made up of branches and bark in very young stands";
    fracBB1 = 0.15, "-", "Share of stem biomass made up of branches and bark in mature stands";
    tBB = 2.0, "years", "Stand age, in years, at which the branch and bark share is midway between its limits";
    rhoMin = 0.45, "Mg/m3 = g/cm3", "Wood basic density of young trees (t/m3, the same as g/cm3)";
    rhoMax = 0.45, "Mg/m3 = g/cm3", "Wood basic density of old trees (t/m3, the same as g/cm3)";
    tRho = 4.0, "years", "Stand age, in years, at which wood density is midway between rhoMin and rhoMax";
    crownshape = 3.0, "-", "Integer code for the geometric solid used to model crowns: 1 cone, 2 ellipsoid, 3 half-ellipsoid, 4 box";
    // Height, volume and crown allometry
    aH = 0.0, "-", "Multiplier in the allometric equation for mean tree height";
    nHB = 0.0, "-", "Exponent of DBH in the allometric equation for mean tree height";
    nHC = 0.0, "-", "Exponent of the competition index in the allometric equation for tree height";
    aV = 0.0, "-", "Multiplier in the allometric equation for stem volume (used only when positive)";
    nVB = 0.0, "-", "Exponent of DBH in the allometric equation for stem volume";
    nVH = 0.0, "-", "Exponent of tree height in the allometric equation for stem volume";
    nVBH = 0.0, "-", "Exponent of the product DBH squared times height in the stem volume equation";
    aK = 0.0, "-", "Multiplier in the allometric equation for crown diameter";
    nKB = 0.0, "-", "Exponent of DBH in the allometric equation for crown diameter";
    nKH = 0.0, "-", "Exponent of tree height in the allometric equation for crown diameter";
    nKC = 0.0, "-", "Exponent of the competition index in the allometric equation for crown diameter";
    nKrh = 0.0, "-", "Exponent of relative tree height in the allometric equation for crown diameter";
    aHL = 0.0, "-", "Multiplier in the allometric equation for live-crown length";
    nHLB = 0.0, "-", "Exponent of DBH in the allometric equation for live-crown length";
    nHLL = 0.0, "-", "Exponent of stand leaf area index in the allometric equation for live-crown length";
    nHLC = 0.0, "-", "Exponent of the competition index in the allometric equation for live-crown length";
    nHLrh = 0.0, "-", "Exponent of relative tree height in the allometric equation for live-crown length";
    // Radiation and unit conversions
    Qa = -90.0, "W/m2", "Intercept of the linear conversion from incoming solar to net radiation";
    Qb = 0.8, "-", "Slope of the linear conversion from incoming solar to net radiation";
    gDM_mol = 24.0, "gDM/mol", "Grams of dry matter produced per mole of carbon fixed";
    molPAR_MJ = 2.3, "mol/MJ", "Moles of photosynthetically active photons per MJ of solar radiation";
}

size_dist_parameters! {
    // Weibull scale of the DBH distribution
    Dscale0 = 0.0, "-", "Intercept (on the log scale) of the model for the Weibull scale of the DBH distribution";
    DscaleB = 0.0, "-", "Coefficient of log mean DBH in the model for the DBH Weibull scale";
    Dscalerh = 0.0, "-", "Coefficient of log relative height in the model for the DBH Weibull scale";
    Dscalet = 0.0, "-", "Coefficient of log stand age in the model for the DBH Weibull scale";
    DscaleC = 0.0, "-", "Coefficient of log competition index in the model for the DBH Weibull scale";
    // Weibull shape of the DBH distribution
    Dshape0 = 0.0, "-", "Intercept (on the log scale) of the model for the Weibull shape of the DBH distribution";
    DshapeB = 0.0, "-", "Coefficient of log mean DBH in the model for the DBH Weibull shape";
    Dshaperh = 0.0, "-", "Coefficient of log relative height in the model for the DBH Weibull shape";
    Dshapet = 0.0, "-", "Coefficient of log stand age in the model for the DBH Weibull shape";
    DshapeC = 0.0, "-", "Coefficient of log competition index in the model for the DBH Weibull shape";
    // Weibull location of the DBH distribution
    Dlocation0 = 0.0, "-", "Intercept (on the log scale) of the model for the Weibull location of the DBH distribution";
    DlocationB = 0.0, "-", "Coefficient of log mean DBH in the model for the DBH Weibull location";
    Dlocationrh = 0.0, "-", "Coefficient of log relative height in the model for the DBH Weibull location";
    Dlocationt = 0.0, "-", "Coefficient of log stand age in the model for the DBH Weibull location";
    DlocationC = 0.0, "-", "Coefficient of log competition index in the model for the DBH Weibull location";
    // Weibull scale of the stem-mass distribution
    wsscale0 = 0.0, "-", "Intercept (on the log scale) of the model for the Weibull scale of the stem-mass distribution";
    wsscaleB = 0.0, "-", "Coefficient of log mean DBH in the model for the stem-mass Weibull scale";
    wsscalerh = 0.0, "-", "Coefficient of log relative height in the model for the stem-mass Weibull scale";
    wsscalet = 0.0, "-", "Coefficient of log stand age in the model for the stem-mass Weibull scale";
    wsscaleC = 0.0, "-", "Coefficient of log competition index in the model for the stem-mass Weibull scale";
    // Weibull shape of the stem-mass distribution
    wsshape0 = 0.0, "-", "Intercept (on the log scale) of the model for the Weibull shape of the stem-mass distribution";
    wsshapeB = 0.0, "-", "Coefficient of log mean DBH in the model for the stem-mass Weibull shape";
    wsshaperh = 0.0, "-", "Coefficient of log relative height in the model for the stem-mass Weibull shape";
    wsshapet = 0.0, "-", "Coefficient of log stand age in the model for the stem-mass Weibull shape";
    wsshapeC = 0.0, "-", "Coefficient of log competition index in the model for the stem-mass Weibull shape";
    // Weibull location of the stem-mass distribution
    wslocation0 = 0.0, "-", "Intercept (on the log scale) of the model for the Weibull location of the stem-mass distribution";
    wslocationB = 0.0, "-", "Coefficient of log mean DBH in the model for the stem-mass Weibull location";
    wslocationrh = 0.0, "-", "Coefficient of log relative height in the model for the stem-mass Weibull location";
    wslocationt = 0.0, "-", "Coefficient of log stand age in the model for the stem-mass Weibull location";
    wslocationC = 0.0, "-", "Coefficient of log competition index in the model for the stem-mass Weibull location";
}

output_variables! {
    // 1 climate
    1, 1, tmp_min, "climate", "C", "Monthly mean of the daily minimum air temperature";
    1, 2, tmp_max, "climate", "C", "Monthly mean of the daily maximum air temperature";
    1, 3, tmp_ave, "climate", "C", "Monthly mean of the daily average air temperature";
    1, 4, frost_days, "climate", "d month-1", "Count of days in the month with frost";
    1, 5, solar_rad, "climate", "MJ m-2 d-1", "Average daily global shortwave radiation received in the month";
    1, 6, day_length, "climate", "s d-1", "Time from sunrise to sunset, in seconds per day";
    1, 7, prcp, "climate", "mm month-1", "Total rainfall for the month";
    1, 8, vpd_day, "climate", "mbar", "Average daytime vapour pressure deficit of the air";
    1, 9, co2, "climate", "ppm", "Atmospheric CO2 mole fraction";
    1, 10, delta13c, "climate", "", "Carbon isotope ratio (delta13C, per mil) of atmospheric CO2";
    // 2 stand
    2, 1, age, "stand", "years", "Age of the cohort, in years";
    2, 2, stems_n, "stand", "trees ha-1", "Number of living stems per hectare";
    2, 3, basal_area, "stand", "m2 ha-1", "Stem cross-sectional area at breast height summed per hectare";
    2, 4, basal_area_prop, "stand", "%", "This species' share of the total stand basal area";
    2, 5, dbh, "stand", "cm", "Average stem diameter at breast height";
    2, 6, height, "stand", "m", "Average tree height";
    2, 7, height_rel, "stand", "-", "Species height over the stocking-weighted mean height of all trees in the stand";
    2, 8, crown_length, "stand", "m", "Average length of the live crown";
    2, 9, crown_width, "stand", "m", "Average horizontal width of a tree crown";
    2, 10, volume, "stand", "m3 ha-1", "Standing stem wood volume per hectare, branches and bark excluded";
    2, 11, volume_mai, "stand", "m3 ha-1 yr-1", "Cumulative volume production divided by age (mean annual increment)";
    2, 12, volume_change, "stand", "m3 ha-1", "Gain in stem volume over the current time step";
    2, 13, volume_cum, "stand", "m3 ha-1", "All volume ever produced: standing plus thinned plus lost to mortality";
    // 3 canopy
    3, 1, layer_id, "canopy", "-", "Index of the canopy layer the species occupies, counting down from 1 at the top";
    3, 2, sla, "canopy", "m2 kg-1", "Current leaf area per unit foliage dry mass";
    3, 3, lai, "canopy", "m2 m-2", "Leaf area index (annual mean for yearly output, final-year value for whole rotation)";
    3, 4, lai_above, "canopy", "m2 m-2", "Leaf area index of the foliage above this species' crowns";
    3, 5, lai_sa_ratio, "canopy", "", "Leaf area of an average tree divided by the surface area of its crown";
    3, 6, canopy_vol_frac, "canopy", "proportion", "Share of the canopy layer's volume that is occupied by crowns";
    3, 7, canopy_cover, "canopy", "-", "Share of the ground area lying under tree crowns";
    3, 8, lambda_v, "canopy", "-", "Correction for vertical canopy structure in the mixed-stand light model";
    3, 9, lambda_h, "canopy", "-", "Correction for horizontal canopy structure in the mixed-stand light model";
    3, 10, aero_resist, "canopy", "s m-1", "Resistance to turbulent vapour exchange between this species' crowns and the air above";
    3, 11, vpd_sp, "canopy", "mbar", "Vapour pressure deficit experienced at this species' crown height";
    // 4 stocks
    4, 1, biom_stem, "stocks", "tDM ha-1", "Dry mass of stems per hectare, counting branches and bark";
    4, 2, biom_root, "stocks", "tDM ha-1", "Dry mass of roots per hectare";
    4, 3, biom_foliage, "stocks", "tDM ha-1", "Dry mass of foliage per hectare";
    4, 4, biom_tree, "stocks", "kgDM/tree", "Average stem dry mass of a single tree";
    4, 5, wood_density, "stocks", "tDM m-3", "Wood basic density (dry mass per unit green volume)";
    4, 6, fracBB, "stocks", "", "Share of stem dry mass that is branches and bark";
    4, 7, biom_loss_foliage, "stocks", "tDM ha-1", "Foliage dry mass shed as litter during the time step";
    4, 8, biom_loss_root, "stocks", "tDM ha-1", "Root dry mass lost to turnover during the time step";
    4, 9, biom_incr_foliage, "stocks", "tDM ha-1", "New foliage dry mass produced during the time step";
    4, 10, biom_incr_root, "stocks", "tDM ha-1", "New root dry mass produced during the time step";
    4, 11, biom_incr_stem, "stocks", "tDM ha-1", "New stem dry mass produced during the time step";
    // 5 modifiers
    5, 1, f_age, "modifiers", "-", "Growth modifier (0 to 1) for the decline of productivity with stand age";
    5, 2, f_vpd, "modifiers", "-", "Growth modifier (0 to 1) for stomatal closure under dry air";
    5, 3, f_tmp, "modifiers", "-", "Growth modifier (0 to 1) for air temperature";
    5, 4, f_tmp_gc, "modifiers", "-", "Temperature modifier applied to canopy conductance";
    5, 5, f_frost, "modifiers", "-", "Growth modifier for production lost on frost days";
    5, 6, f_sw, "modifiers", "-", "Growth modifier (0 to 1) for soil water availability";
    5, 7, f_nutr, "modifiers", "-", "Growth modifier (0 to 1) for site fertility";
    5, 8, f_calpha, "modifiers", "-", "Effect of atmospheric CO2 concentration on canopy quantum efficiency";
    5, 9, f_cg, "modifiers", "-", "Effect of atmospheric CO2 concentration on canopy conductance";
    5, 10, f_phys, "modifiers", "-", "Joint VPD, soil water and age limitation acting on canopy conductance and quantum efficiency";
    5, 11, gammaF, "modifiers", "-", "Foliage litterfall rate in effect for the month";
    5, 12, f_transp_scale, "modifiers", "", "Factor by which water use is scaled back when soil water falls short of demand";
    // 6 production
    6, 1, gpp, "production", "tDM ha-1", "Gross primary production during the time step, as dry mass";
    6, 2, npp, "production", "tDM ha-1", "Net primary production during the time step, as dry mass";
    6, 3, apar, "production", "MJ m-2 month-1", "Photosynthetically active radiation absorbed by the canopy";
    6, 4, fi, "production", "-", "Fraction of incoming PAR absorbed by this species";
    6, 5, alpha_c, "production", "mol mol-1", "Canopy quantum efficiency once all growth modifiers are applied";
    6, 6, epsilon_gpp, "production", "gDM MJ-1", "Radiation-use efficiency: gross production per unit absorbed radiation";
    6, 7, epsilon_npp, "production", "gDM MJ-1", "Radiation-use efficiency: net production per unit absorbed radiation";
    6, 8, epsilon_biom_stem, "production", "gDM MJ-1", "Radiation-use efficiency expressed as stem mass gained per unit absorbed radiation";
    6, 9, npp_fract_stem, "production", "-", "Share of net production allocated to stems";
    6, 10, npp_fract_foliage, "production", "-", "Share of net production allocated to foliage";
    6, 11, npp_fract_root, "production", "-", "Share of net production allocated to roots";
    6, 12, pFS, "production", "-", "Current foliage-to-stem allocation ratio";
    6, 13, biom_foliage_debt, "production", "tDM ha-1", "Net production still owed to rebuilding foliage before growth resumes (deciduous)";
    // 7 water use
    7, 1, conduct_canopy, "water_use", "m s-1", "Conductance of the canopy to water vapour";
    7, 2, conduct_soil, "water_use", "m s-1", "Conductance of the soil surface to water vapour";
    7, 3, evapotra_soil, "water_use", "mm (= kg per m2)", "Water evaporated from the soil surface during the time step";
    7, 4, prcp_interc, "water_use", "mm", "Rain caught by the canopy and evaporated during the time step";
    7, 5, prcp_interc_fract, "water_use", "-", "Share of rainfall caught by the canopy";
    7, 6, prcp_runoff, "water_use", "mm", "Water lost from the root zone as surface runoff or deep drainage";
    7, 7, irrig_supl, "water_use", "mm", "Extra irrigation needed to keep soil water at or above its set minimum";
    7, 8, wue, "water_use", "gDM mm-1", "Net production per unit of evapotranspiration (meaningful for single-species stands only)";
    7, 9, wue_transp, "water_use", "gDM mm-1", "Net production per unit of water transpired";
    7, 10, evapo_transp, "water_use", "mm (= kg per m2)", "Total water lost to evapotranspiration during the time step";
    7, 11, transp_veg, "water_use", "mm (= kg per m2)", "Water transpired by the canopy during the time step";
    7, 12, asw, "water_use", "mm", "Plant-available water held in the root zone";
    7, 13, water_runoff_polled, "water_use", "mm", "Excess water carried over in the pooled store";
    // 8 mortality and management
    8, 1, biom_tree_max, "mortality_management", "kg tree-1", "Self-thinning ceiling on mean stem mass per tree at the current stocking";
    8, 2, gammaN, "mortality_management", "month-1", "Monthly rate of stem loss not caused by crowding, e.g. from age or stress";
    8, 3, mort_thinn, "mortality_management", "trees ha-1", "Stems per hectare lost to self-thinning (crowding) in the time step";
    8, 4, mort_stress, "mortality_management", "trees ha-1", "Stems per hectare lost to background or stress mortality in the time step";
    // 9 wood delta13C
    9, 1, Gc_mol, "wood_delta", "mol/m2 s", "Molar canopy conductance for CO2 uptake, used in the 13C discrimination model";
    9, 2, Gw_mol, "wood_delta", "mol/m2 s", "Molar canopy conductance for water vapour loss, used in the 13C discrimination model";
    9, 3, D13CNewPS, "wood_delta", "", "Modelled delta13C (per mil) of freshly fixed assimilates";
    9, 4, D13CTissue, "wood_delta", "", "Modelled delta13C (per mil) of tissue such as tree-ring wood";
    9, 5, InterCi, "wood_delta", "ppm", "CO2 concentration inside the leaf air spaces";
    // 10 Weibull size distribution and bias correction
    10, 1, Dweibullscale, "weibull", "-", "Scale of the Weibull distribution fitted to tree diameters";
    10, 2, Dweibullshape, "weibull", "-", "Shape of the Weibull distribution fitted to tree diameters";
    10, 3, Dweibulllocation, "weibull", "-", "Location (lower bound) of the Weibull distribution fitted to tree diameters";
    10, 4, wsweibullscale, "weibull", "-", "Scale of the Weibull distribution fitted to single-tree stem mass";
    10, 5, wsweibullshape, "weibull", "-", "Shape of the Weibull distribution fitted to single-tree stem mass";
    10, 6, wsweibulllocation, "weibull", "-", "Location (lower bound) of the Weibull distribution fitted to single-tree stem mass";
    10, 7, CVdbhDistribution, "weibull", "proportion", "Spread of tree diameters, as standard deviation over the mean";
    10, 8, CVwsDistribution, "weibull", "proportion", "Spread of single-tree stem masses, as standard deviation over the mean";
    10, 9, wsrelBias, "weibull", "proportion", "Relative bias correction applied when DBH is derived from mean stem mass";
    10, 10, DrelBiaspFS, "weibull", "proportion", "Relative bias correction applied when pFS is derived from mean DBH";
    10, 11, DrelBiasheight, "weibull", "proportion", "Relative bias correction applied when mean height is derived from mean DBH";
    10, 12, DrelBiasBasArea, "weibull", "proportion", "Relative bias correction applied when mean tree basal area is derived from mean DBH";
    10, 13, DrelBiasLCL, "weibull", "proportion", "Relative bias correction applied when live-crown length is derived from mean DBH";
    10, 14, DrelBiasCrowndiameter, "weibull", "proportion", "Relative bias correction applied when crown diameter is derived from mean DBH";
}
