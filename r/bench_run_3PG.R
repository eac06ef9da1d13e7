# BENCHMARKS.md: run_3PG on Solling (the r3PG vignette's stand, 564 months, thinnings), including
# the R-side conversion of inputs and outputs, measured with bench::mark.
#   THREEPG_SHARED=../shared Rscript r/bench_run_3PG.R
library(threepg)
shared <- Sys.getenv("THREEPG_SHARED", "../shared")
case <- file.path(shared, "reference", "solling_vignette_s1", "inputs")
rd <- function(f) read.csv(file.path(case, f), stringsAsFactors = FALSE, check.names = FALSE)
site <- rd("site.csv"); species <- rd("species.csv"); climate <- rd("climate.csv")
thinning <- rd("thinning.csv"); parameters <- rd("parameters.csv")
res <- bench::mark(
  df_out_TRUE = run_3PG(site, species, climate, thinning, parameters, check_input = TRUE, df_out = TRUE),
  df_out_FALSE = run_3PG(site, species, climate, thinning, parameters, check_input = TRUE, df_out = FALSE),
  check = FALSE, min_iterations = 200, time_unit = "ms"
)
print(res[, c("expression", "min", "median", "itr/sec", "mem_alloc", "n_itr")])
