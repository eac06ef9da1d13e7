# Where the reference data lives: THREEPG_SHARED, else `shared` beside the project root (this
# file is r/threepg/tests/testthat/ in the project). Without it the reference tests skip, and
# say so loudly; under CI (CI=true) a missing folder is a failure.
shared_dir <- function() {
  env <- Sys.getenv("THREEPG_SHARED")
  candidates <- c(env, file.path(getwd(), "..", "..", "..", "..", "..", "shared"))
  for (d in candidates[candidates != ""]) {
    if (dir.exists(file.path(d, "reference"))) return(normalizePath(d))
  }
  NULL
}

need_shared <- function() {
  d <- shared_dir()
  if (is.null(d)) {
    if (identical(Sys.getenv("CI"), "true")) {
      stop("the reference data is missing: set THREEPG_SHARED to the shared/ folder")
    }
    message("\n*** threepg: reference data not found (set THREEPG_SHARED); reference tests SKIPPED ***")
    skip("reference data not found: set THREEPG_SHARED to the shared/ folder")
  }
  d
}

# The threepg command line, for the gradient comparisons: THREEPG_BIN, else the project's
# release build.
cli_path <- function() {
  env <- Sys.getenv("THREEPG_BIN")
  candidates <- c(env, file.path(getwd(), "..", "..", "..", "..", "target", "release", "threepg"))
  for (p in candidates[candidates != ""]) if (file.exists(p)) return(normalizePath(p))
  NULL
}

need_cli <- function() {
  p <- cli_path()
  if (is.null(p)) {
    if (identical(Sys.getenv("CI"), "true")) stop("the threepg command is missing: set THREEPG_BIN")
    skip("the threepg command line was not found (set THREEPG_BIN)")
  }
  p
}

# The inputs of a reference case, read by `reader` (read.csv as an r3PG user does, or the
# package's exact reader), with the case's settings.
case_inputs <- function(case, reader) {
  f <- function(name) {
    p <- file.path(case, "inputs", paste0(name, ".csv"))
    if (file.exists(p)) reader(p) else NULL
  }
  s <- read.csv(file.path(case, "resolved", "settings.csv"), stringsAsFactors = FALSE)
  list(site = f("site"), species = f("species"), climate = f("climate"), thinning = f("thinning"),
       parameters = f("parameters"), size_dist = f("size_dist"),
       settings = stats::setNames(as.list(s$value), s$setting))
}

r_csv <- function(p) read.csv(p, stringsAsFactors = FALSE, check.names = FALSE)

run_case <- function(inp, ...) {
  # the cases' implausible values (asw_i 999 above asw_max, ...) give warnings, as in r3PG
  suppressWarnings(run_3PG(inp$site, inp$species, inp$climate, inp$thinning, inp$parameters,
                           inp$size_dist, inp$settings, ...))
}

# The output catalogue as r3PG ships it (group_id, variable_id, variable_name, variable_group).
i_output <- function(shared) r_csv(file.path(shared, "data", "r3pg_tables", "i_output.csv"))

# The expected 4-D array of a case from its long reference output (read exactly): unused slots
# 0, masked cohort-months NA, and the slots the reference leaves out as undefined marked in
# `skip` (a logical array).
expected_array <- function(case, species, file = "output.csv") {
  out <- read_3PG_table(file.path(case, file))
  n_m <- max(out$month_index)
  n_s <- length(species)
  e <- array(0, dim = c(n_m, n_s, 10, 15))
  s <- match(out$species, species)
  idx <- cbind(out$month_index, s, out$group_id, out$variable_id)
  e[idx] <- out$value
  written <- array(FALSE, dim = dim(e))
  written[idx] <- TRUE
  # slots that r3PG writes but the reference omits as undefined (Weibull without correct_bias)
  cat <- i_output(dirname(dirname(case)))
  real <- !grepl("^var_", cat$variable_name) & cat$variable_name != "volume_extracted"
  skip <- array(FALSE, dim = dim(e))
  for (k in which(real)) {
    g <- cat$group_id[k]
    v <- cat$variable_id[k]
    if (!any(written[, , g, v])) skip[, , g, v] <- TRUE
  }
  st <- matrix(e[, , 2, 2], n_m, n_s)
  masked <- is.na(st) & !is.nan(st)
  e[array(masked, dim = dim(e))] <- NA_real_
  list(array = e, skip = skip, n_months = n_m, first = out$date[1])
}

# Whether two arrays hold the same bits: NA (masked) against NA, NaN against NaN, numbers equal.
same_bits <- function(a, b) {
  identical(is.na(a) & !is.nan(a), is.na(b) & !is.nan(b)) && identical(is.nan(a), is.nan(b)) &&
    isTRUE(all(a[!is.na(a)] == b[!is.na(b)]))
}

# Within `tol` relative to max(1, |b|), with the same NA/NaN/Inf pattern.
close_to <- function(a, b, tol = 1e-12) {
  if (!identical(is.na(a) & !is.nan(a), is.na(b) & !is.nan(b)) || !identical(is.nan(a), is.nan(b))) return(FALSE)
  fin <- is.finite(b)
  if (!identical(is.finite(a), fin) || !all(a[!fin & !is.na(b)] == b[!fin & !is.na(b)])) return(FALSE)
  max(c(0, abs(a[fin] - b[fin]) / pmax(1, abs(b[fin])))) <= tol
}
