//! The monthly simulation loop, in r3PG's order (`s_3PG_f` of `md_3PG.f95`):
//! new cohorts → dormancy (+ size correction) → light → modifiers → GPP/NPP → water balance →
//! δ13C → allocation and growth → size correction → volume → thinning (+ correction) → stress
//! mortality (+ correction) → self-thinning (+ correction) → output.

use crate::allocation;
use crate::catalogue::{Parameters, SizeDist, Var};
use crate::constants::{days_in_month, previous_month};
use crate::corrections::Corrections;
use crate::inputs::{Inputs, SubModel};
use crate::isotopes::{self, IsotopeClimate};
use crate::light;
use crate::modifiers;
use crate::mortality;
use crate::output::{ClimateRow, MonthView, Observer};
use crate::real::{Block, Mask, Real};
use crate::size_distribution::{self as size, SizeContext};
use crate::solar;
use crate::state::{Bias, Cohort, MonthTables, Water};
use crate::thinning;
use crate::water;

/// Options that change how r3PG-compatible the run is.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct RunOptions {
    /// Reproduce the very first call of r3PG in a process, whose (static) `b_cor` flag starts
    /// true and forces an extra size correction at the start of month 2. Later calls, and so
    /// every calibration loop, do not: the default (`false`) matches those.
    pub first_call: bool,
    /// Corrections of r3PG's behaviours that look wrong (`docs/r3pg-differences.md`); the
    /// default, none, is r3PG bit for bit.
    pub corrections: Corrections,
}

/// Whether calendar month `m` (0 = December of the year before, r3PG's "month − 1" of January)
/// is in the leafless season of a species with leaf growth month `lg` and leaf fall month `lf`
/// (both already truncated to integers): `lf ≤ m ≤ lg` when `lg > lf` (southern seasons),
/// `m < lg or m ≥ lf` when `lg < lf`; never when they are equal (evergreen).
#[inline(always)]
pub fn dormant<R: Real>(m: usize, lg: R, lf: R) -> R::Mask {
    let m = R::cst(m as f64);
    let south = lg.gt(lf) & m.ge(lf) & m.le(lg);
    let north = lg.lt(lf) & (m.lt(lg) | m.ge(lf));
    south | north
}

/// Per-run constants of one species.
struct SpeciesConstants<R> {
    /// Parameters with r3PG's overwrite fN0 := 1 where fNn = 0.
    pars: Parameters<R>,
    pfs_power: R,
    pfs_const: R,
    f_calphax: R,
    f_cg0: R,
    sw_const: R,
    sw_power: R,
    leaf_grow: R,
    leaf_fall: R,
    /// The nutrition modifier (fertility does not change within a run).
    f_nutr: R,
    /// 12·(start year − planted year) + start month − planted month − 1: age in months at row 0 is
    /// `age_offset + 1`.
    age_offset: f64,
}

/// Runs the model on `inputs`, handing the state of every month to `observer`.
///
/// The inputs must have been validated (see the `threepg-io` crate); the model itself does
/// not check them and computes what r3PG computes, NaN included.
pub fn run<R: Real, O: Observer<R>>(inputs: &Inputs<R>, options: &RunOptions, observer: &mut O) {
    Simulation::new(inputs, options.corrections).run(options, observer, |_, _| {});
}

/// What a run carries from one month to the next: every cohort's numbers, the water balance
/// and the flag of a pending size correction. Everything else a month step reads is fixed for
/// the run (the inputs and what [`run`] derives from them once) or the calendar.
pub struct Carried<'x, R: Real> {
    cohorts: &'x mut [Cohort<R>],
    water: &'x mut Water<R>,
    b_cor: &'x mut R::Mask,
}

impl<R: Real> Carried<'_, R> {
    /// Calls `number` on every carried number (cohort by cohort in [`Cohort::for_each_mut`]'s
    /// order, then the water balance in [`Water::for_each_mut`]'s) and `mask` on the flag.
    pub fn visit(&mut self, mut number: impl FnMut(&mut R), mask: impl FnOnce(&mut R::Mask)) {
        for co in self.cohorts.iter_mut() {
            co.for_each_mut(&mut number);
        }
        self.water.for_each_mut(&mut number);
        mask(self.b_cor);
    }
}

/// [`run`], with `before_month(r, carried)` called before the step of every row `r` ≥ 1 (after
/// the observer has seen row `r − 1`) and once more after the last row, with `r` the number of
/// rows. A code generator traces the month step as a function of
/// the carried numbers by replacing them there with symbols (threepg-gpu); the model runs as
/// [`run`] whatever the callback reads.
pub fn run_stepwise<R: Real, O: Observer<R>>(
    inputs: &Inputs<R>,
    options: &RunOptions,
    observer: &mut O,
    before_month: impl FnMut(usize, Carried<'_, R>),
) {
    Simulation::new(inputs, options.corrections).run(options, observer, before_month);
}

struct Simulation<'a, R: Real> {
    inputs: &'a Inputs<R>,
    consts: Vec<SpeciesConstants<R>>,
    day_length: [R; 12],
    zenith: [R; 12],
    air_pressure: R,
    corrections: Corrections,
}

impl<'a, R: Real> Simulation<'a, R> {
    fn new(inputs: &'a Inputs<R>, corrections: Corrections) -> Self {
        let c = R::cst;
        let site = &inputs.site;
        let consts = inputs
            .species
            .iter()
            .map(|sp| {
                let mut pars = sp.parameters;
                pars.fN0 = R::select(pars.fNn.eq(c(0.0)), c(1.0), pars.fN0);
                let pfs_power = (pars.pFS20 / pars.pFS2).ln() / c(20.0f64 / 2.0).ln();
                let pfs_const = pars.pFS2 / c(2.0).powf(pfs_power);
                let (sw_const, sw_power) = modifiers::soil_class_constants(site.soil_class, &pars);
                SpeciesConstants {
                    pfs_power,
                    pfs_const,
                    f_calphax: pars.fCalpha700 / (c(2.0) - pars.fCalpha700),
                    f_cg0: pars.fCg700 / (c(2.0) * pars.fCg700 - c(1.0)),
                    sw_const,
                    sw_power,
                    f_nutr: modifiers::nutrition(sp.fertility, pars.fN0, pars.fNn),
                    leaf_grow: pars.leafgrow.trunc(),
                    leaf_fall: pars.leaffall.trunc(),
                    age_offset: 12.0 * (site.from.year - sp.planted.year) as f64 + site.from.month as f64
                        - sp.planted.month as f64
                        - 1.0,
                    pars,
                }
            })
            .collect();
        let day_length = solar::day_length_fraction(site.latitude, corrections).map(|d| c(86400.0) * d);
        Simulation {
            inputs,
            consts,
            day_length,
            zenith: solar::solar_zenith_angle(site.latitude, corrections),
            air_pressure: c(101.3) * (-c(1.0) * site.altitude.trunc() / c(8200.0)).exp(),
            corrections,
        }
    }

    /// Whether species `s` is leafless in calendar month `m` (see [`dormant`]).
    #[inline(always)]
    fn dormant(&self, s: usize, m: usize) -> R::Mask {
        dormant::<R>(m, self.consts[s].leaf_grow, self.consts[s].leaf_fall)
    }

    /// Age (years) of species `s` in output row `r` (0-based).
    #[inline(always)]
    fn age(&self, s: usize, r: usize) -> f64 {
        (self.consts[s].age_offset + (r + 1) as f64) / 12.0
    }

    /// The state-independent values of every species in row `r`, calendar month `month`, into
    /// `out` (reused from month to month).
    #[inline(always)]
    fn tables_into(&self, out: &mut Vec<MonthTables<R>>, r: usize, month: usize) {
        let cl = &self.inputs.climate;
        let c = R::cst;
        let fix = self.corrections;
        out.clear();
        // a plain loop, not an iterator adapter, so that the whole of it is inlined into the
        // month step (see `Real::vectorized`)
        for (s, k) in self.consts.iter().enumerate() {
            let p = &k.pars;
            let age = self.age(s, r);
            let age_m = if r == 0 { age } else { age - 1.0 / 12.0 };
            let am = c(age_m);
            let (f_calpha, f_cg) = modifiers::co2(cl.co2[r], k.f_calphax, k.f_cg0);
            out.push(MonthTables {
                age,
                age_m,
                sla: modifiers::age_curve(am, p.SLA0, p.SLA1, p.tSLA, c(2.0), fix),
                frac_bb: modifiers::age_curve(am, p.fracBB0, p.fracBB1, p.tBB, c(1.0), fix),
                wood_density: modifiers::age_curve(am, p.rhoMin, p.rhoMax, p.tRho, c(1.0), fix),
                gamma_n: modifiers::age_curve(c(age), p.gammaN0, p.gammaN1, p.tgammaN, p.ngammaN, fix),
                gamma_f: modifiers::litterfall_rate(am, p.gammaF1, p.gammaF0, p.tgammaF),
                f_age: modifiers::age(am, p),
                f_tmp: modifiers::temperature(cl.tmp_ave[r], p.Tmin, p.Topt, p.Tmax),
                // under phys_model 1 only the initial month's value is ever seen (then it is 1)
                f_tmp_gc: if r == 0 || self.inputs.settings.phys_model == SubModel::Mix {
                    modifiers::temperature((cl.tmp_ave[r] + cl.tmp_max[r]) / c(2.0), p.Tmin, p.Topt, p.Tmax)
                } else {
                    c(1.0)
                },
                f_frost: modifiers::frost(p.kF, cl.frost_days[r], c(days_in_month(month)), fix),
                f_calpha,
                f_cg,
            });
        }
    }

    fn run<O: Observer<R>>(
        &self,
        options: &RunOptions,
        observer: &mut O,
        mut before_month: impl FnMut(usize, Carried<'_, R>),
    ) {
        let mut run = Run::initial(self, Reported::of(observer));
        observer.month(&run.view(0));
        run.stand.b_cor = R::Mask::splat(options.first_call);
        for r in 1..self.inputs.n_months() {
            let stand = &mut run.stand;
            before_month(r, Carried { cohorts: &mut stand.cohorts, water: &mut stand.water, b_cor: &mut stand.b_cor });
            run.step(r);
            observer.month(&run.view(r));
        }
        let (n, stand) = (self.inputs.n_months(), &mut run.stand);
        before_month(n, Carried { cohorts: &mut stand.cohorts, water: &mut stand.water, b_cor: &mut stand.b_cor });
    }
}

/// Per-run constants of every species, in the layout the processes take (views of the
/// [`Simulation`]'s, and the site's effective minimum soil water).
struct Constants<'s, 'a, R: Real> {
    pars: Vec<&'s Parameters<R>>,
    size_dist: Vec<&'a SizeDist<R>>,
    pfs_power: Vec<R>,
    pfs_const: Vec<R>,
    /// min(asw_min, asw_max), mm.
    asw_min: R,
}

/// The state of the stand between months: what one month hands to the next.
struct Stand<R: Real> {
    cohorts: Vec<Cohort<R>>,
    water: Water<R>,
    /// Calendar month of the current row.
    month: usize,
    /// Lanes whose sizes must be corrected (r3PG's `b_cor`).
    b_cor: R::Mask,
}

/// Values of the current month only, in buffers reused from month to month (no allocation in
/// the month loop).
struct Scratch<R: Real> {
    /// The state-independent values of every species this month.
    tables: Vec<MonthTables<R>>,
    /// Copies of the tables' wood density and age, as the size routine reads them.
    wood_density: Vec<R>,
    age: Vec<f64>,
    powers: Vec<size::SizePowers<R>>,
    /// The cohorts before a size correction of some lanes only.
    sizes_before: Vec<Cohort<R>>,
    /// The lanes whose crowns and pFS are still to be computed from their last size correction
    /// ([`size::Crowns`], by [`Run::crowns`] where they are read), with that correction's
    /// competition index; `None` where none is due (no value is kept across months).
    crowns_due: Option<(R::Mask, R)>,
    dormant_now: Vec<R::Mask>,
    dormant_before: Vec<R::Mask>,
    npp: Vec<R>,
    /// Basal-area shares before self-thinning.
    bap: Vec<R>,
    /// The climate of the month last computed, as the output reports it (copied inside the
    /// month step's compiled block, so that [`Run::view`] only lends it).
    climate: ClimateRow<R>,
    shares: Vec<R>,
}

/// The output-only quantities of the month step (nothing in the model reads them) that a run
/// computes, as its observer reads them ([`Observer::reads`]).
#[derive(Clone, Copy, Debug)]
struct Reported {
    /// `volume`, `volume_mai`, `volume_change`, `volume_cum` (and the volume they start from).
    volume: bool,
    /// `epsilon_gpp`, `epsilon_npp`, `epsilon_biom_stem`.
    light_use: bool,
    /// `wue`, `wue_transp`.
    water_use: bool,
}

impl Reported {
    /// What `observer` reads.
    fn of<R: Real, O: Observer<R>>(observer: &O) -> Self {
        let any = |vars: &[Var]| vars.iter().any(|&v| observer.reads(v));
        Reported {
            volume: any(&[Var::volume, Var::volume_mai, Var::volume_change, Var::volume_cum]),
            light_use: any(&[Var::epsilon_gpp, Var::epsilon_npp, Var::epsilon_biom_stem]),
            water_use: any(&[Var::wue, Var::wue_transp]),
        }
    }
}

/// `v` refilled with `f(0), …, f(n − 1)` by a plain loop. (`Vec::extend` of a mapped iterator
/// runs in a function of its own, which LLVM kept out of line: compiled for the baseline
/// instruction set, outside the month step's block, its lane arithmetic ran on SSE2.)
#[inline(always)]
fn refill<T>(v: &mut Vec<T>, n: usize, mut f: impl FnMut(usize) -> T) {
    v.clear();
    for i in 0..n {
        v.push(f(i));
    }
}

/// One run in progress: the simulation's constants, the stand's state and this month's
/// scratch values. Each method is one process of r3PG's monthly step, in its order.
struct Run<'s, 'a, R: Real> {
    sim: &'s Simulation<'a, R>,
    constants: Constants<'s, 'a, R>,
    stand: Stand<R>,
    scratch: Scratch<R>,
    reported: Reported,
}

impl<'s, 'a, R: Real> Run<'s, 'a, R> {
    /// The initial state (output row 0), for a run computing the output-only quantities of
    /// `reported`.
    fn initial(sim: &'s Simulation<'a, R>, reported: Reported) -> Self {
        let c = R::cst;
        let zero = c(0.0);
        let inputs = sim.inputs;
        let site = &inputs.site;
        let n = inputs.species.len();
        let month = site.from.month as usize;
        let mut run = Run {
            sim,
            constants: Constants {
                pars: sim.consts.iter().map(|k| &k.pars).collect(),
                size_dist: inputs.species.iter().map(|s| &s.size_dist).collect(),
                pfs_power: sim.consts.iter().map(|k| k.pfs_power).collect(),
                pfs_const: sim.consts.iter().map(|k| k.pfs_const).collect(),
                asw_min: R::select(site.asw_min.gt(site.asw_max), site.asw_max, site.asw_min),
            },
            stand: Stand {
                cohorts: vec![Cohort::zero(); n],
                water: Water {
                    asw: zero,
                    conduct_soil: zero,
                    evapotra_soil: zero,
                    prcp_runoff: zero,
                    irrig_supl: zero,
                    evapo_transp: zero,
                    f_transp_scale: zero,
                    water_runoff_polled: zero,
                },
                month,
                b_cor: R::Mask::splat(false),
            },
            scratch: Scratch {
                tables: Vec::with_capacity(n),
                wood_density: vec![zero; n],
                age: vec![0.0; n],
                powers: vec![size::SizePowers::default(); n],
                sizes_before: Vec::with_capacity(n),
                crowns_due: None,
                dormant_now: Vec::with_capacity(n),
                dormant_before: Vec::with_capacity(n),
                npp: Vec::with_capacity(n),
                bap: Vec::with_capacity(n),
                shares: Vec::with_capacity(n),
                climate: ClimateRow::of(&inputs.climate, 0, sim.day_length[month - 1]),
            },
            reported,
        };
        run.stand.water.asw = site.asw_i.min(site.asw_max).max(run.constants.asw_min);
        run.load_tables(0);
        for s in 0..n {
            let (co, t, p) = (&mut run.stand.cohorts[s], &run.scratch.tables[s], run.constants.pars[s]);
            if t.age >= 0.0 {
                set_stocks(co, &inputs.species[s]);
            }
            let d = run.sim.dormant(s, month);
            co.biom_foliage_debt = R::select(d, co.biom_foliage, co.biom_foliage_debt);
            co.biom_foliage = co.biom_foliage.set_where(d, zero);
            if t.age >= 0.0 {
                co.biom_tree = co.biom_stem * c(1000.0) / co.stems_n;
                co.dbh = (co.biom_tree / p.aWS).powf(c(1.0) / p.nWS);
                co.basal_area =
                    co.dbh.sq() / c(4.0) * c(crate::constants::pi(sim.corrections)) * co.stems_n / c(10000.0);
                co.lai = co.biom_foliage * t.sla * c(0.1);
            }
        }
        let competition = size::competition(&run.stand.cohorts, &run.scratch.wood_density);
        for (co, p) in run.stand.cohorts.iter_mut().zip(&run.constants.pars) {
            co.height = size::initial_height(inputs.settings.height_model, p, co.dbh, competition);
        }
        run.correct_sizes(R::Mask::splat(true));
        run.crowns();
        for ((co, p), t) in run.stand.cohorts.iter_mut().zip(&run.constants.pars).zip(&run.scratch.tables) {
            co.volume = volume(co, p, t);
            co.volume_cum = co.volume;
            co.volume_old = co.volume;
            co.volume_mai = co.volume_cum / c(t.age);
        }
        set_basal_area_prop(&mut run.stand.cohorts);
        run
    }

    /// The state-independent values of output row `r` (and their copies the size routine reads).
    #[inline(always)]
    fn load_tables(&mut self, r: usize) {
        self.sim.tables_into(&mut self.scratch.tables, r, self.stand.month);
        for (s, x) in self.scratch.tables.iter().enumerate() {
            self.scratch.wood_density[s] = x.wood_density;
            self.scratch.age[s] = x.age;
        }
    }

    /// One month, row `r` ≥ 1 (compiled for the CPU's widest SIMD where `R` holds many runs).
    fn step(&mut self, r: usize) {
        R::vectorized(MonthStep { run: self, r });
    }

    /// One month, row `r` ≥ 1, in r3PG's order.
    #[inline(always)]
    fn step_body(&mut self, r: usize) {
        self.stand.month = self.stand.month % 12 + 1;
        self.load_tables(r);
        self.new_cohorts();
        self.dormancy();
        self.correct_sizes_if_needed();
        self.crowns();
        self.light(r);
        self.production();
        self.water_balance(r);
        if self.sim.inputs.settings.calculate_d13c {
            self.isotopes(r);
        }
        self.growth();
        self.update_tree_mass_and_lai();
        self.correct_sizes(R::Mask::splat(true));
        self.volume();
        self.management();
        self.stress_mortality();
        self.self_thinning();
        self.crowns();
        if self.sim.corrections.has(Corrections::D8) {
            self.restate_volume();
        }
        set_basal_area_prop(&mut self.stand.cohorts);
        self.efficiencies();
        self.scratch.climate = ClimateRow::of(&self.sim.inputs.climate, r, self.sim.day_length[self.stand.month - 1]);
    }

    /// The state as the output of row `r` (the last row computed).
    fn view(&self, r: usize) -> MonthView<'_, R> {
        MonthView {
            index: r,
            date: self.sim.inputs.date(r),
            cohorts: &self.stand.cohorts,
            tables: &self.scratch.tables,
            water: &self.stand.water,
            climate: &self.scratch.climate,
            weibull_defined: self.sim.inputs.settings.correct_bias,
        }
    }

    /// The size routine's month-level inputs.
    fn size_context<'x>(
        sim: &'x Simulation<'a, R>,
        constants: &'x Constants<'s, 'a, R>,
        age: &'x [f64],
        wood_density: &'x [R],
    ) -> SizeContext<'x, R> {
        let settings = sim.inputs.settings;
        SizeContext {
            pars: &constants.pars,
            size_dist: &constants.size_dist,
            pfs_power: &constants.pfs_power,
            pfs_const: &constants.pfs_const,
            age,
            wood_density,
            height_model: settings.height_model,
            correct_bias: settings.correct_bias,
            corrections: sim.corrections,
        }
    }

    /// r3PG's two calls of the size routine, for the lanes of `mask` (up to the heights; their
    /// crowns and pFS are due, [`Run::crowns`]).
    fn correct_sizes(&mut self, mask: R::Mask) {
        let cx = Self::size_context(self.sim, &self.constants, &self.scratch.age, &self.scratch.wood_density);
        let competition = correct_sizes_masked(
            &mut self.stand.cohorts,
            &cx,
            mask,
            &mut self.scratch.powers,
            &mut self.scratch.sizes_before,
        );
        self.scratch.crowns_due = Some(match self.scratch.crowns_due {
            Some((due, kept)) => (due | mask, R::select(mask, competition, kept)),
            None => (mask, competition),
        });
    }

    /// The crowns and pFS of the lanes whose sizes were corrected since they were last computed
    /// (see [`size::correct`]): before anything reads them (the light and isotope processes,
    /// the allocation, the month's outputs). Each lane's are those of its last correction, as
    /// in r3PG, whose later calls of the size routine overwrite the earlier ones' crowns.
    fn crowns(&mut self) {
        let Some((due, competition)) = self.scratch.crowns_due.take() else {
            return;
        };
        let cx = Self::size_context(self.sim, &self.constants, &self.scratch.age, &self.scratch.wood_density);
        let sp = &mut self.stand.cohorts;
        R::vectorized(size::Crowns { sp, cx: &cx, due, competition, powers: &mut self.scratch.powers });
    }

    /// The size correction where something changed the stand (`b_cor`), then clears the flag.
    #[inline(always)]
    fn correct_sizes_if_needed(&mut self) {
        if self.stand.b_cor.any() {
            self.correct_sizes(self.stand.b_cor);
            self.stand.b_cor = R::Mask::splat(false);
        }
    }

    #[inline(always)]
    fn update_tree_mass_and_lai(&mut self) {
        update_tree_mass_and_lai(&mut self.stand.cohorts, &self.scratch.tables);
    }

    /// Cohorts whose age is exactly 0 this month get their tabled stems and stocks.
    #[inline(always)]
    fn new_cohorts(&mut self) {
        for (s, co) in self.stand.cohorts.iter_mut().enumerate() {
            if self.scratch.tables[s].age == 0.0 {
                if self.sim.corrections.has(Corrections::D16) {
                    *co = Cohort::zero(); // the state of the months before it existed goes
                }
                set_stocks(co, &self.sim.inputs.species[s]);
                self.stand.b_cor = R::Mask::splat(true);
            }
        }
    }

    /// Leaf-out (potential LAI from the foliage debt) and leaf fall (foliage into the debt).
    #[inline(always)]
    fn dormancy(&mut self) {
        let (c, zero) = (R::cst, R::cst(0.0));
        let n = self.stand.cohorts.len();
        let (sim, month) = (self.sim, self.stand.month);
        refill(
            &mut self.scratch.dormant_now,
            n,
            #[inline(always)]
            |s| sim.dormant(s, month),
        );
        let before = previous_month(month, sim.corrections);
        refill(
            &mut self.scratch.dormant_before,
            n,
            #[inline(always)]
            |s| sim.dormant(s, before),
        );
        for (s, co) in self.stand.cohorts.iter_mut().enumerate() {
            let leaf_out = !self.scratch.dormant_now[s] & self.scratch.dormant_before[s];
            co.lai = R::select(leaf_out, co.biom_foliage_debt * self.scratch.tables[s].sla * c(0.1), co.lai);
            let leaf_fall = self.scratch.dormant_now[s] & !self.scratch.dormant_before[s];
            co.biom_foliage_debt = R::select(leaf_fall, co.biom_foliage, co.biom_foliage_debt);
            co.biom_foliage = co.biom_foliage.set_where(leaf_fall, zero);
            co.lai = co.lai.set_where(leaf_fall, zero);
            self.stand.b_cor = self.stand.b_cor | leaf_out | leaf_fall;
        }
    }

    /// Absorbed radiation and the VPD each cohort sees.
    #[inline(always)]
    fn light(&mut self, r: usize) {
        let c = R::cst;
        let cl = &self.sim.inputs.climate;
        let month = self.stand.month;
        match self.sim.inputs.settings.light_model {
            SubModel::Pjs => {
                for (s, co) in self.stand.cohorts.iter_mut().enumerate() {
                    let (srad, d) = light::pjs_month_radiation(&cl.srad, r, month, s, self.sim.corrections);
                    let (cover, apar) =
                        light::pjs(self.scratch.tables[s].age_m, self.constants.pars[s], co.lai, srad, d);
                    co.canopy_cover = cover;
                    co.apar = apar;
                    co.vpd_sp = cl.vpd_day[r];
                }
            }
            SubModel::Mix => {
                let days = c(days_in_month(month));
                let zenith = self.sim.zenith[month - 1];
                light::mix(
                    &mut self.stand.cohorts,
                    &self.constants.pars,
                    cl.srad[r],
                    zenith,
                    days,
                    self.sim.corrections,
                );
                let ln2 = c(2.0f64.ln());
                for (co, p) in self.stand.cohorts.iter_mut().zip(&self.constants.pars) {
                    co.vpd_sp = cl.vpd_day[r] * (co.lai_above * (-ln2) / p.cVPD).exp();
                }
            }
        }
    }

    /// Aerodynamic resistance, the modifiers that depend on the state, and GPP.
    #[inline(always)]
    fn production(&mut self) {
        let (c, zero) = (R::cst, R::cst(0.0));
        let inputs = self.sim.inputs;
        water::aero_resistance(&mut self.stand.cohorts, &self.constants.pars, self.sim.corrections);
        for (s, co) in self.stand.cohorts.iter_mut().enumerate() {
            let (k, p, t) = (&self.sim.consts[s], self.constants.pars[s], &mut self.scratch.tables[s]);
            co.f_vpd = modifiers::vpd(p.CoeffCond, co.vpd_sp);
            co.f_sw = modifiers::soil_water(self.stand.water.asw, inputs.site.asw_max, k.sw_const, k.sw_power);
            co.f_nutr = k.f_nutr;
            match inputs.settings.phys_model {
                SubModel::Pjs => {
                    co.f_phys = co.f_vpd.min(co.f_sw) * t.f_age;
                    t.f_tmp_gc = c(1.0);
                }
                SubModel::Mix => co.f_phys = co.f_vpd * co.f_sw * t.f_age,
            }
            let alpha = p.alphaCx * co.f_nutr * t.f_tmp * t.f_frost * t.f_calpha * co.f_phys;
            co.alpha_c = alpha.set_where(co.lai.eq(zero), zero);
            let epsilon = p.gDM_mol * p.molPAR_MJ * co.alpha_c;
            co.gpp = epsilon * co.apar / c(100.0);
        }
    }

    /// Conductance, transpiration, interception, the soil-water bucket, and the scaling of
    /// production to the water actually used (NPP into `self.scratch.npp`).
    #[inline(always)]
    fn water_balance(&mut self, r: usize) {
        let (c, zero) = (R::cst, R::cst(0.0));
        let inputs = self.sim.inputs;
        let (cl, site) = (&inputs.climate, &inputs.site);
        let days = c(days_in_month(self.stand.month));
        let dl = self.sim.day_length[self.stand.month - 1];
        let lai_total = water::canopy_conductance(
            &mut self.stand.cohorts,
            &self.constants.pars,
            &self.scratch.tables,
            &mut self.scratch.shares,
        );
        let w = &mut self.stand.water;
        w.conduct_soil = water::soil_conductance(w.asw, site.asw_max);
        w.evapotra_soil = match inputs.settings.transp_model {
            SubModel::Pjs => {
                water::transpiration_pjs(&mut self.stand.cohorts, &self.constants.pars, cl.srad[r], dl, days);
                zero
            }
            SubModel::Mix => water::transpiration_mix(
                &mut self.stand.cohorts,
                &self.constants.pars,
                cl.srad[r],
                cl.vpd_day[r],
                dl,
                days,
                w.conduct_soil,
                self.sim.corrections,
            ),
        };
        let transp_total = self.stand.cohorts.iter().fold(zero, |a, s| a + s.transp_veg) + w.evapotra_soil;
        let interc_total = water::interception(
            &mut self.stand.cohorts,
            &self.constants.pars,
            cl.prcp[r],
            lai_total,
            &self.scratch.shares,
            self.sim.corrections,
        );
        water::bucket(w, cl.prcp[r], transp_total, interc_total, self.constants.asw_min, site.asw_max);
        let scale = w.f_transp_scale;
        let rescale = transp_total.gt(zero) & scale.lt(c(1.0));
        let factor = (w.evapo_transp - interc_total) / transp_total;
        let single = self.stand.cohorts.len() == 1;
        let water_use = self.reported.water_use;
        self.scratch.npp.clear();
        for (co, p) in self.stand.cohorts.iter_mut().zip(&self.constants.pars) {
            let npp_s = co.gpp * p.Y * scale;
            co.gpp = co.gpp * scale;
            co.npp_f = npp_s;
            co.transp_veg = R::select(rescale, factor * co.transp_veg, co.transp_veg);
            if water_use {
                let wue = c(100.0) * npp_s / w.evapo_transp;
                co.wue = if single { wue.or_zero(w.evapo_transp.ne(zero)) } else { zero };
                co.wue_transp = (c(100.0) * npp_s / co.transp_veg).or_zero(co.transp_veg.gt(zero));
            }
            self.scratch.npp.push(npp_s);
        }
        w.evapotra_soil = R::select(rescale, factor * w.evapotra_soil, w.evapotra_soil);
    }

    /// δ13C diagnostics.
    #[inline(always)]
    fn isotopes(&mut self, r: usize) {
        let cl = &self.sim.inputs.climate;
        let icl = IsotopeClimate {
            days: R::cst(days_in_month(self.stand.month)),
            tmp_ave: cl.tmp_ave[r],
            co2: cl.co2[r],
            d13catm: cl.d13catm[r],
            air_pressure: self.sim.air_pressure,
        };
        for (co, p) in self.stand.cohorts.iter_mut().zip(&self.constants.pars) {
            isotopes::discrimination(co, p, &icl);
        }
    }

    /// Partitioning of NPP, litterfall, root turnover and the foliage debt.
    #[inline(always)]
    fn growth(&mut self) {
        for (s, co) in self.stand.cohorts.iter_mut().enumerate() {
            let p = self.constants.pars[s];
            let (root, stem, foliage) =
                allocation::partitioning(p, self.sim.inputs.species[s].fertility, co.f_phys, co.pfs);
            co.npp_fract_root = root;
            co.npp_fract_stem = stem;
            co.npp_fract_foliage = foliage;
            let first_dormant = self.scratch.dormant_now[s] & !self.scratch.dormant_before[s];
            let resting =
                mortality::resting(co, self.scratch.dormant_now[s], self.scratch.tables[s].age, self.sim.corrections);
            allocation::grow(co, p, self.scratch.npp[s], self.scratch.tables[s].gamma_f, resting, first_dormant);
        }
    }

    /// Stand volume and its increment (before thinning and mortality, as r3PG).
    ///
    /// r3PG clamps the increment at 0 and sets it to 0 without leaves (D8); with
    /// [`Corrections::D8`] it is the signed change from the end of the last month, which
    /// [`Run::restate_volume`] then sets after mortality too, so that `volume_cum` sums the
    /// growth only: standing plus thinned plus dead volume, as the catalogue defines it.
    /// Skipped where the observer reads no volume ([`Reported`]).
    #[inline(always)]
    fn volume(&mut self) {
        if !self.reported.volume {
            return;
        }
        let (c, zero) = (R::cst, R::cst(0.0));
        let signed = self.sim.corrections.has(Corrections::D8);
        for ((co, p), t) in self.stand.cohorts.iter_mut().zip(&self.constants.pars).zip(&self.scratch.tables) {
            co.volume = volume(co, p, t);
            let change = co.volume - co.volume_old;
            co.volume_change = if signed {
                change
            } else {
                let change = change.set_where(co.lai.eq(zero), zero);
                change.set_where(change.le(zero), zero)
            };
            co.volume_cum += co.volume_change;
            co.volume_old = co.volume;
            co.volume_mai = co.volume_cum / c(t.age);
        }
    }

    /// The due thinning events; then sizes and the volume bookkeeping point where trees went.
    #[inline(always)]
    fn management(&mut self) {
        for (s, co) in self.stand.cohorts.iter_mut().enumerate() {
            let events = &self.sim.inputs.species[s].thinning;
            if !events.is_empty() {
                let (age, dormant) = (self.scratch.tables[s].age, self.scratch.dormant_now[s]);
                self.stand.b_cor = self.stand.b_cor | thinning::apply(co, events, age, dormant, self.sim.corrections);
            }
        }
        if self.stand.b_cor.any() {
            self.update_tree_mass_and_lai();
            self.correct_sizes_if_needed();
            self.restate_volume();
        }
    }

    /// The standing volume of the current stocks and sizes, which the next increment starts
    /// from (after thinning; with [`Corrections::D8`] after mortality too). Skipped where the
    /// observer reads no volume ([`Reported`]).
    #[inline(always)]
    fn restate_volume(&mut self) {
        if !self.reported.volume {
            return;
        }
        for ((co, p), t) in self.stand.cohorts.iter_mut().zip(&self.constants.pars).zip(&self.scratch.tables) {
            co.volume = volume(co, p, t);
            co.volume_old = co.volume;
        }
    }

    /// Density-independent mortality, then sizes where trees died.
    #[inline(always)]
    fn stress_mortality(&mut self) {
        for (s, co) in self.stand.cohorts.iter_mut().enumerate() {
            let resting =
                mortality::resting(co, self.scratch.dormant_now[s], self.scratch.tables[s].age, self.sim.corrections);
            self.stand.b_cor = self.stand.b_cor
                | mortality::stress(co, self.constants.pars[s], self.scratch.tables[s].gamma_n, resting);
        }
        if self.stand.b_cor.any() {
            self.update_tree_mass_and_lai();
            self.correct_sizes_if_needed();
        }
    }

    /// Self-thinning, then sizes where trees died.
    #[inline(always)]
    fn self_thinning(&mut self) {
        let ba_total = self.stand.cohorts.iter().fold(R::cst(0.0), |a, s| a + s.basal_area);
        let cohorts = &self.stand.cohorts;
        refill(
            &mut self.scratch.bap,
            cohorts.len(),
            #[inline(always)]
            |s| cohorts[s].basal_area / ba_total,
        );
        for (s, co) in self.stand.cohorts.iter_mut().enumerate() {
            co.basal_area_prop = self.scratch.bap[s];
            let resting =
                mortality::resting(co, self.scratch.dormant_now[s], self.scratch.tables[s].age, self.sim.corrections);
            self.stand.b_cor =
                self.stand.b_cor | mortality::self_thinning(co, self.constants.pars[s], self.scratch.bap[s], resting);
        }
        if self.stand.b_cor.any() {
            self.update_tree_mass_and_lai();
            self.correct_sizes_if_needed();
        }
    }

    /// Light-use efficiencies (0 without absorbed light); skipped where the observer reads none
    /// ([`Reported`]).
    #[inline(always)]
    fn efficiencies(&mut self) {
        if !self.reported.light_use {
            return;
        }
        let (c, zero) = (R::cst, R::cst(0.0));
        for co in self.stand.cohorts.iter_mut() {
            let no_light = co.apar.eq(zero);
            co.epsilon_gpp = (c(100.0) * co.gpp / co.apar).set_where(no_light, zero);
            co.epsilon_npp = (c(100.0) * co.npp_f / co.apar).set_where(no_light, zero);
            co.epsilon_biom_stem = (c(100.0) * co.biom_incr_stem / co.apar).set_where(no_light, zero);
        }
    }
}

/// [`Run::step`] as a [`Block`] (the size routine inside is a block of its own).
struct MonthStep<'x, 's, 'a, R: Real> {
    run: &'x mut Run<'s, 'a, R>,
    r: usize,
}

impl<R: Real> Block for MonthStep<'_, '_, '_, R> {
    type Output = ();
    #[inline(always)]
    fn run(self) {
        self.run.step_body(self.r)
    }
}

/// Gives a cohort its tabled stems and stocks (at the start, or when it is planted).
fn set_stocks<R: Real>(co: &mut Cohort<R>, input: &crate::inputs::Species<R>) {
    co.stems_n = input.stems_n;
    co.biom_stem = input.biom_stem;
    co.biom_foliage = input.biom_foliage;
    co.biom_root = input.biom_root;
}

/// Mean stem mass per tree (kg; 0 without trees) and LAI from the current stocks.
#[inline(always)]
fn update_tree_mass_and_lai<R: Real>(sp: &mut [Cohort<R>], t: &[MonthTables<R>]) {
    let c = R::cst;
    for (co, t) in sp.iter_mut().zip(t) {
        co.biom_tree = (co.biom_stem * c(1000.0) / co.stems_n).set_where(co.stems_n.eq(c(0.0)), c(0.0));
        co.lai = co.biom_foliage * t.sla * c(0.1);
    }
}

/// Basal area share of every cohort.
#[inline(always)]
fn set_basal_area_prop<R: Real>(sp: &mut [Cohort<R>]) {
    let total = sp.iter().fold(R::cst(0.0), |a, s| a + s.basal_area);
    for co in sp.iter_mut() {
        co.basal_area_prop = co.basal_area / total;
    }
}

/// Stand stem volume (m³/ha): `WS (1 − fracBB)/ρ`, or the allometry
/// `aV D^nVB H^nVH (D² H)^nVBH N` when aV > 0.
#[inline(always)]
fn volume<R: Real>(co: &Cohort<R>, p: &Parameters<R>, t: &MonthTables<R>) -> R {
    R::select_with(
        p.aV.gt(R::cst(0.0)),
        #[inline(always)]
        || p.aV * co.dbh.powf(p.nVB) * co.height.powf(p.nVH) * (co.dbh * co.dbh * co.height).powf(p.nVBH) * co.stems_n,
        #[inline(always)]
        || co.biom_stem * (R::cst(1.0) - t.frac_bb) / t.wood_density,
    )
}

/// r3PG's two consecutive calls of the size routine (competition recomputed before each),
/// applied only to the lanes in `mask`: the calls are not idempotent, so lanes that did not
/// trigger them keep their sizes.
fn correct_sizes_masked<R: Real>(
    sp: &mut [Cohort<R>],
    cx: &SizeContext<R>,
    mask: R::Mask,
    powers: &mut [size::SizePowers<R>],
    before: &mut Vec<Cohort<R>>,
) -> R {
    let all = mask.all();
    if !all {
        before.clear();
        before.extend_from_slice(sp);
    }
    let competition = R::vectorized(size::TwoCalls { sp, cx, powers });
    if !all {
        for (co, old) in sp.iter_mut().zip(before.iter()) {
            co.dbh = R::select(mask, co.dbh, old.dbh);
            co.basal_area = R::select(mask, co.basal_area, old.basal_area);
            co.height = R::select(mask, co.height, old.height);
            co.bias = Bias::select(mask, &co.bias, &old.bias);
        }
    }
    competition
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dormancy_seasons() {
        // northern deciduous: leaves grow in April (4), fall in November (11)
        let d = |m| dormant::<f64>(m, 4.0, 11.0);
        assert!(d(1) && d(3) && !d(4) && !d(10) && d(11) && d(12));
        assert!(d(0)); // "month 0" (December before January) as r3PG
                       // southern: grow in October (10), fall in May (5)
        let s = |m| dormant::<f64>(m, 10.0, 5.0);
        assert!(!s(4) && s(5) && s(10) && !s(11));
        assert!(!dormant::<f64>(6, 0.0, 0.0));
    }
}
