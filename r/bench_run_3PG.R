# BENCHMARKS.md: run_3PG on Solling (the r3PG vignette's stand, 564 months, thinnings), including
# the R-side conversion of inputs and outputs, measured with bench::mark. When r3PG is installed
# (or R3PG_LIB names the library that holds it), r3PG's run_3PG runs in the same bench::mark
# call, interleaved with threepg's, and the two outputs are checked to be identical first.
#   THREEPG_SHARED=../shared [R3PG_LIB=/path/to/lib] Rscript r/bench_run_3PG.R
library(threepg)
shared <- Sys.getenv("THREEPG_SHARED", "../shared")
case <- file.path(shared, "reference", "solling_vignette_s1", "inputs")
rd <- function(f) read.csv(file.path(case, f), stringsAsFactors = FALSE, check.names = FALSE)
site <- rd("site.csv"); species <- rd("species.csv"); climate <- rd("climate.csv")
thinning <- rd("thinning.csv"); parameters <- rd("parameters.csv")
r3pg_lib <- Sys.getenv("R3PG_LIB", "")
have_r3pg <- requireNamespace("r3PG", lib.loc = if (nzchar(r3pg_lib)) c(r3pg_lib, .libPaths()) else NULL,
                              quietly = TRUE)
# The arguments of r3PG's compiled entry point `s_3PG_c` for inputs as r3PG's prepare_input
# returns them: site, species and climate matrices (months as year and month numbers), the
# thinning array, parameter and size-distribution matrices (one column per species), the counts
# of species, months, thinning rows and each species' thinnings, and the integer settings.
core_arguments <- function(p) {
  year_month <- function(x) as.numeric(strsplit(as.character(x), "-", fixed = TRUE)[[1]][1:2])
  s <- p$site
  site_m <- matrix(c(s$latitude, s$altitude, s$soil_class, s$asw_i, s$asw_min, s$asw_max, year_month(s$from)), nrow = 1)
  sp <- p$species
  planted <- matrix(vapply(sp$planted, year_month, numeric(2)), ncol = 2, byrow = TRUE)
  species_m <- cbind(planted, sp$fertility, sp$stems_n, sp$biom_stem, sp$biom_root, sp$biom_foliage)
  forcing <- c("tmp_min", "tmp_max", "tmp_ave", "prcp", "srad", "frost_days", "vpd_day", "co2", "d13catm")
  climate_m <- as.matrix(p$climate[, forcing])
  n_sp <- nrow(species_m)
  thinnings <- as.integer(colSums(matrix(!is.na(p$thinning[, 1, ]), ncol = n_sp)))
  list(site_m, species_m, climate_m, p$thinning, as.matrix(p$parameters[, -1]), as.matrix(p$size_dist[, -1]),
       n_sp, nrow(climate_m), dim(p$thinning)[1], thinnings, as.integer(unlist(p$settings)))
}
calls <- alist(
  df_out_TRUE = threepg::run_3PG(site, species, climate, thinning, parameters, check_input = TRUE, df_out = TRUE),
  df_out_FALSE = threepg::run_3PG(site, species, climate, thinning, parameters, check_input = TRUE, df_out = FALSE)
)
if (have_r3pg) {
  cat("r3PG", format(utils::packageVersion("r3PG", lib.loc = c(r3pg_lib, .libPaths()))), "found: run side by side\n")
  # The same call on both packages first gives the same numbers, to the bit (NA and NaN alike),
  # except r3PG's eight Weibull outputs (group 10), which it leaves uninitialised without correct_bias = 1
  # and threepg gives as NaN (docs/r.md, "Differences from r3PG").
  ours <- threepg::run_3PG(site, species, climate, thinning, parameters, check_input = TRUE, df_out = FALSE)
  theirs <- r3PG::run_3PG(site, species, climate, thinning, parameters, check_input = TRUE, df_out = FALSE)
  defined <- !(slice.index(ours, 3) == 10 & slice.index(ours, 4) <= 8)
  stopifnot(identical(dim(ours), dim(theirs)), all(is.nan(ours[!defined])),
            identical(is.na(ours[defined]), is.na(theirs[defined])),
            identical(ours[defined & !is.na(ours)], theirs[defined & !is.na(theirs)]))
  long_ours <- threepg::run_3PG(site, species, climate, thinning, parameters, check_input = TRUE, df_out = TRUE)
  long_theirs <- r3PG::run_3PG(site, species, climate, thinning, parameters, check_input = TRUE, df_out = TRUE)
  catalogue <- r3PG::i_output
  weibull <- catalogue$variable_name[catalogue$group_id == 10 & catalogue$variable_id <= 8]
  long_theirs <- long_theirs[!(long_theirs$variable %in% weibull), ]
  rownames(long_theirs) <- NULL
  stopifnot(identical(names(long_ours), names(long_theirs)), identical(lapply(long_ours, class), lapply(long_theirs, class)),
            identical(long_ours$date, long_theirs$date), identical(long_ours$variable, long_theirs$variable),
            identical(long_ours$value, long_theirs$value))
  cat("outputs identical (array and long table)\n")
  # r3PG's compiled core alone: its entry point called on the matrices that r3PG's run_3PG makes
  # of the prepared inputs (checked to give run_3PG's array), and run_3PG on prepared inputs
  # without its checks.
  prepared <- r3PG::prepare_input(site, species, climate, thinning, parameters, NULL, list())
  core <- core_arguments(prepared)
  call_core <- function() do.call(.Call, c(list("s_3PG_c"), core, list(PACKAGE = "r3PG")))
  kept <- !is.na(theirs) & slice.index(theirs, 3) != 10
  stopifnot(identical(call_core()[kept], theirs[kept]))
  calls <- c(calls, alist(
    r3PG_df_out_TRUE = r3PG::run_3PG(site, species, climate, thinning, parameters, check_input = TRUE, df_out = TRUE),
    r3PG_df_out_FALSE = r3PG::run_3PG(site, species, climate, thinning, parameters, check_input = TRUE, df_out = FALSE),
    r3PG_no_check = r3PG::run_3PG(prepared$site, prepared$species, prepared$climate, prepared$thinning,
                                  prepared$parameters, prepared$size_dist, prepared$settings,
                                  check_input = FALSE, df_out = FALSE),
    r3PG_core = call_core()
  ))
}
res <- do.call(bench::mark, c(calls, list(check = FALSE, min_iterations = 200, time_unit = "ms")))
print(res[, c("expression", "min", "median", "itr/sec", "mem_alloc", "n_itr")])
if (have_r3pg) {
  ratio <- function(stat, form) {
    as.numeric(res[[stat]][as.character(res$expression) == paste0("r3PG_", form)]) /
      as.numeric(res[[stat]][as.character(res$expression) == form])
  }
  for (form in c("df_out_TRUE", "df_out_FALSE")) {
    cat(sprintf("%s: threepg is %.1fx faster than r3PG by the median, %.1fx by the minimum\n",
                form, ratio("median", form), ratio("min", form)))
  }
}
