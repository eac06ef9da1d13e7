# The R face of threepg: conversions only. Each function turns its arguments into plain columns,
# calls one Rust function (src/rust/src/lib.rs), and turns the result into r3PG's objects.
# Every check is made in Rust, by the crates the command line uses.

# A data frame (or anything as.data.frame takes) as a named list of double or character
# columns: numbers and logicals as doubles (NA stays NA), everything else (text, factors,
# dates) as text, NA text as an empty cell.
.columns <- function(x, name) {
  if (is.null(x)) return(NULL)
  if (!is.data.frame(x)) {
    x <- tryCatch(as.data.frame(x, stringsAsFactors = FALSE), error = function(e)
      stop(sprintf("%s: expected a data frame (%s)", name, conditionMessage(e)), call. = FALSE))
  }
  cols <- lapply(x, function(col) {
    if (is.numeric(col) || is.logical(col)) {
      as.double(col)
    } else {
      col <- as.character(col)
      col[is.na(col)] <- ""
      col
    }
  })
  names(cols) <- names(x)
  cols
}

# The settings list as the settings table `setting,value`.
.settings <- function(settings) {
  if (is.null(settings)) settings <- list()
  if (!is.list(settings)) settings <- as.list(settings)
  nm <- names(settings)
  if (length(settings) > 0 && (is.null(nm) || any(nm == ""))) {
    stop("settings: a named list is needed, e.g. list(light_model = 2, correct_bias = 1)", call. = FALSE)
  }
  value <- vapply(settings, function(v) paste(format(v, digits = 17, scientific = FALSE), collapse = " "), "")
  list(setting = if (is.null(nm)) character() else nm, value = unname(value))
}

.tables <- function(site, species, climate, thinning, parameters, size_dist, settings) {
  list(
    site = .columns(site, "site"), species = .columns(species, "species"),
    climate = .columns(climate, "climate"), thinning = .columns(thinning, "thinning"),
    parameters = .columns(parameters, "parameters"), size_dist = .columns(size_dist, "size_dist"),
    settings = .settings(settings)
  )
}

.warn <- function(w) for (line in w) warning(line, call. = FALSE)

.note <- function(n) for (line in n) message("note: ", line)

# The corrections of r3PG's behaviours to turn on (docs/r3pg-differences.md), as the command
# line's --correct takes them: NULL for none, c("D1", "D7"), "D1,D7" or "all".
.correct <- function(correct) {
  if (is.null(correct)) return("")
  if (!is.character(correct)) stop("correct: NULL, \"all\" or names such as c(\"D1\", \"D7\") are needed", call. = FALSE)
  paste(correct, collapse = ",")
}

# Standard deviations by observed variable: a named numeric vector (NULL for none).
.sigma <- function(sigma) {
  if (is.null(sigma)) return(numeric())
  if (length(sigma) > 0 && is.null(names(sigma))) {
    stop("sigma: a named vector is needed, e.g. c(biom_stem = 3, dbh = 0.5)", call. = FALSE)
  }
  sigma
}

# One number (as a double), or NULL for the default.
.number <- function(x, name) {
  if (is.null(x)) return(NULL)
  if (!is.numeric(x) || length(x) != 1 || is.na(x)) stop(sprintf("%s: one number is needed", name), call. = FALSE)
  as.double(x)
}

.Date <- function(days) structure(days, class = "Date")

# Calls a Rust function, which answers list(ok = value) or list(error = message); an error
# becomes an R error (a plain condition, without the call).
.rust <- function(f) {
  out <- f()
  if (!is.null(out$error)) stop(out$error, call. = FALSE)
  out$ok
}

#' @title Runs a 3-PG simulation, as r3PG's run_3PG does
#'
#' @description Runs the 3-PGpjs or 3-PGmix model on one stand and returns what r3PG 0.1.7's
#' \code{run_3PG} returns, computed bit for bit as r3PG computes it (by the Rust library
#' threepg). An r3PG script changes only its \code{library()} line.
#' @param site data frame, one row: \code{latitude, altitude, soil_class, asw_i, asw_min,
#'   asw_max, from, to} (\code{from}, \code{to} as \code{"YYYY-MM"}, or Dates).
#' @param species data frame, one row per species or cohort: \code{species, planted, fertility,
#'   stems_n, biom_stem, biom_root, biom_foliage}.
#' @param climate data frame of monthly climate: \code{year, month, tmp_min, tmp_max, prcp, srad,
#'   frost_days} and optionally \code{tmp_ave, vpd_day, co2, d13catm}; 12 rows without
#'   \code{year} are a mean year, repeated.
#' @param thinning \code{NULL} or a data frame \code{species, age, stems_n, stem, root, foliage}.
#' @param parameters \code{NULL} or a data frame whose first column names the parameters and
#'   with one column per species; parameters not given take r3PG's defaults, NA cells are NA.
#' @param size_dist \code{NULL} or the same for the 30 Weibull coefficients (needed with
#'   \code{correct_bias = 1}).
#' @param settings named list of r3PG's settings (\code{light_model, transp_model, phys_model,
#'   height_model, correct_bias, calculate_d13c}); those not given take r3PG's defaults.
#' @param check_input kept for r3PG's signature: the inputs are always checked and prepared
#'   (r3PG's \code{prepare_input}, with stricter checks), since the model needs prepared inputs.
#' @param df_out \code{TRUE}: the long data frame; \code{FALSE}: the 4-D array.
#' @param first_call \code{TRUE} reproduces r3PG's very first call in an R session, which
#'   differs with \code{correct_bias = 1} (see the package documentation).
#' @param correct \code{NULL} (r3PG's behaviour), \code{"all"} or a character vector of the
#'   corrections of r3PG's behaviours to turn on, such as \code{c("D1", "D7")} (threepg's
#'   docs/r3pg-differences.md lists them; the command line's \code{--correct}). With any
#'   correction on the results are no longer r3PG's, and a message says so.
#' @return With \code{df_out = TRUE} a data.frame with columns \code{date} (Date, last day of the month),
#' \code{species}, \code{group}, \code{variable} (character) and \code{value} (numeric): every
#' cell of the array that is not NA or NaN, months fastest, then species, groups and slots, with
#' the array positions as row names, as r3PG builds it. With \code{df_out = FALSE} the numeric
#' array \code{[month, species, group_id, variable_id]} of dimensions \code{c(months, species, 10,
#' 15)}: unused slots 0, all slots of a cohort NA in months where it is not planted yet or has no
#' trees. Month 1 is the initial state.
#'
#' Input errors are R errors whose message names the table (the argument), the row (as R
#' numbers the rows of the data frame) and the column; warnings (implausible values) are R
#' warnings.
#' @seealso \code{\link{run_3PG_batch}}, \code{\link{grad_3PG}}, \code{\link{example_stand}}
#' @examples
#' ex <- example_stand()
#' out <- run_3PG(ex$site, ex$species, ex$climate, ex$thinning, ex$parameters,
#'                settings = ex$settings)
#' head(out)
#' out[out$variable == "biom_stem" & format(out$date, "%m") == "12", ][1:3, ]
#' a <- run_3PG(ex$site, ex$species, ex$climate, ex$thinning, ex$parameters, df_out = FALSE)
#' dim(a)
#' a[360, 1, 4, ]
#' @export
run_3PG <- function(site, species, climate, thinning = NULL, parameters = NULL, size_dist = NULL,
                    settings = list(), check_input = TRUE, df_out = TRUE, first_call = FALSE,
                    correct = NULL) {
  tables <- .tables(site, species, climate, thinning, parameters, size_dist, settings)
  out <- .rust(function() .Call(wrap__threepg_run, tables, isTRUE(first_call), .correct(correct),
                                isTRUE(df_out)))
  .warn(out$warnings)
  .note(out$notes)
  out$result
}

#' @title Many 3-PG runs of one stand with other parameter values
#'
#' @description Runs the stand once per parameter set, on SIMD lanes and all cores, keeping only the chosen
#' variables at the chosen months. Every run equals \code{run_3PG} with the same parameters, bit
#' for bit.
#' @param site,species,climate,thinning,parameters,size_dist,settings,first_call,correct as for
#'   \code{\link{run_3PG}}: the base stand.
#' @param parameter_sets data frame with an optional \code{run} id column, an optional
#'   \code{species} column (then one row per run and species), and one column per parameter by
#'   r3PG name (\code{alphaCx}, or \code{alphaCx:SPECIES} for one species); NA keeps the stand's
#'   value. Errors name the row as a spreadsheet does (the header is row 1, the first set row 2),
#'   as the command line does for the same table.
#' @param variables character vector of output variables (r3PG names).
#' @param at character vector of months: \code{"last"}, \code{"first"} or \code{"YYYY-MM"}.
#' @param device \code{"cpu"} (the batch engine), \code{"cuda"} (the first NVIDIA GPU: the
#'   model traced and compiled into a kernel at run time; needs the CUDA driver and NVRTC 12;
#'   within 1e-9 of \code{"cpu"}; an error says what is missing) or \code{"cpu-kernel"} (that
#'   kernel compiled for this CPU, bit for bit \code{"cpu"}'s).
#' @param precision \code{"double"}, or \code{"single"} to compute in float32: on the CPU engine
#'   twice the runs per vector, on a kernel \code{float} (its error against double is in the
#'   project's docs/single-precision.md and docs/gpu.md).
#' @return A data.frame \code{run} (character), \code{species}, \code{variable}, \code{date}
#' (Date), \code{value}; masked cells are left out.
#' @examples
#' ex <- example_stand()
#' sets <- data.frame(run = c("low", "mid", "high"), alphaCx = c(0.04, 0.05, 0.06))
#' run_3PG_batch(ex$site, ex$species, ex$climate, ex$thinning, ex$parameters,
#'               parameter_sets = sets, variables = c("biom_stem", "dbh"), at = c("2010-12", "last"))
#' @export
run_3PG_batch <- function(site, species, climate, thinning = NULL, parameters = NULL, size_dist = NULL,
                          settings = list(), parameter_sets, variables, at = "last", first_call = FALSE,
                          correct = NULL, device = "cpu", precision = "double") {
  tables <- .tables(site, species, climate, thinning, parameters, size_dist, settings)
  sets <- .columns(parameter_sets, "parameter_sets")
  out <- .rust(function() .Call(wrap__threepg_batch, tables, sets, as.character(variables),
                                as.character(at), isTRUE(first_call), .correct(correct),
                                as.character(device), as.character(precision)))
  .warn(out$warnings)
  .note(out$notes)
  data.frame(run = out$run, species = out$species, variable = out$variable,
             date = .Date(out$date), value = out$value, stringsAsFactors = FALSE)
}

.gradient <- function(tables, wrt, values, objective, observations, sigma, mode, first_call, correct) {
  mode <- match.arg(mode, c("reverse", "forward"))
  sigma <- .sigma(sigma)
  .rust(function() .Call(wrap__threepg_gradient, tables, as.character(wrt), as.double(values),
                         objective, .columns(observations, "observations"),
                         as.character(names(sigma)), as.double(sigma), mode == "reverse",
                         isTRUE(first_call), .correct(correct)))
}

#' @title Exact gradient of one 3-PG output
#'
#' @description The value of one output at one month and its exact derivatives (forward-mode dual numbers or
#' a reverse-mode tape) with respect to parameters, initial stocks, site values, thinning and
#' climate inputs. The same computation and the same table as \code{threepg gradient}.
#' @param site,species,climate,thinning,parameters,size_dist,settings,first_call,correct as for
#'   \code{\link{run_3PG}}.
#' @param wrt character vector of inputs: parameter names (\code{"alphaCx"}, or
#'   \code{"alphaCx:SPECIES"}), \code{"initial:biom_stem"}, \code{"site:asw_i"},
#'   \code{"climate:tmp_ave:12"}, \code{"size_dist:Dscale0:SPECIES"}, \code{"thinning:..."}.
#' @param objective \code{"variable:NAME[:SPECIES]@@last"} (or \code{@@first},
#'   \code{@@YYYY-MM}).
#' @param mode \code{"reverse"} (a tape, one sweep; the default, as on the command line) or \code{"forward"} (dual numbers).
#' @return A data.frame \code{input}, \code{species}, \code{value}: the row \code{objective} holds
#' the objective's value, then one row per input with its derivative (\code{species} empty for
#' inputs of no species). A NaN objective has NaN derivatives.
#' @examples
#' ex <- example_stand()
#' grad_3PG(ex$site, ex$species, ex$climate, ex$thinning, ex$parameters,
#'          wrt = c("alphaCx", "pFS20", "initial:biom_stem"), objective = "variable:biom_stem@@last")
#' @export
grad_3PG <- function(site, species, climate, thinning = NULL, parameters = NULL, size_dist = NULL,
                     settings = list(), wrt, objective = "variable:biom_stem@last",
                     mode = c("reverse", "forward"), first_call = FALSE, correct = NULL) {
  tables <- .tables(site, species, climate, thinning, parameters, size_dist, settings)
  if (!is.character(objective) || length(objective) != 1) {
    stop("objective: one text such as \"variable:biom_stem@last\" is needed", call. = FALSE)
  }
  g <- .gradient(tables, wrt, numeric(), objective, NULL, NULL, mode, first_call, correct)
  .warn(g$warnings)
  .note(g$notes)
  data.frame(input = c("objective", g$input), species = c("", g$species),
             value = c(g$value, g$gradient), stringsAsFactors = FALSE)
}

#' @title The Gaussian log-likelihood of observations, with its exact gradient, for optim()
#'
#' @description Builds the log-likelihood of observations (as the r3PG vignette defines it: independent
#' Gaussian errors with one standard deviation per observed variable) as a function of the
#' inputs named in \code{wrt}, with its exact gradient. \code{fn} and \code{gr} are the negative
#' log-likelihood and its gradient, ready for \code{optim(par, fn, gr, method = "L-BFGS-B")}.
#' @param site,species,climate,thinning,parameters,size_dist,settings,first_call,correct as for
#'   \code{\link{run_3PG}}.
#' @param observations data frame with \code{date} (\code{"YYYY-MM"}), optionally
#'   \code{species}, and one column per output variable (NA = not observed).
#' @param sigma named numeric vector of standard deviations, e.g. \code{c(dbh = 1)}; observed
#'   variables without one are left out (with a message).
#' @param wrt the inputs to vary, as for \code{\link{grad_3PG}}; \code{"sigma:dbh"} varies a
#'   standard deviation.
#' @param mode \code{"reverse"} (a tape, one sweep; the default, as on the command line) or \code{"forward"} (dual numbers).
#' @return A list: \code{par} (the stand's values of the \code{wrt} inputs, named),
#' \code{loglik(par)} and \code{gradient(par)} (the log-likelihood and its gradient),
#' \code{fn(par)} and \code{gr(par)} (their negatives, for minimisers). Values and gradients of
#' one \code{par} are computed once and shared by the four functions.
#' @examples
#' ex <- example_stand()
#' obs <- data.frame(date = c("2010-12", "2020-12"), dbh = c(24, 30))
#' ll <- loglik_3PG(ex$site, ex$species, ex$climate, ex$thinning, ex$parameters,
#'                  observations = obs, sigma = c(dbh = 1), wrt = c("alphaCx", "sigma:dbh"))
#' ll$loglik(ll$par)
#' fit <- optim(ll$par, ll$fn, ll$gr, method = "L-BFGS-B",
#'              lower = c(0.01, 0.1), upper = c(0.1, 10), control = list(maxit = 20))
#' fit$par
#' @export
loglik_3PG <- function(site, species, climate, thinning = NULL, parameters = NULL, size_dist = NULL,
                       settings = list(), observations, sigma, wrt, mode = c("reverse", "forward"),
                       first_call = FALSE, correct = NULL) {
  tables <- .tables(site, species, climate, thinning, parameters, size_dist, settings)
  wrt <- as.character(wrt)
  mode <- match.arg(mode)
  eval_at <- function(par) {
    g <- .gradient(tables, wrt, if (missing(par)) numeric() else par, NULL, observations, sigma,
                   mode, first_call, correct)
    g
  }
  first <- eval_at()
  .warn(first$warnings)
  .note(first$notes)
  if (length(first$unused) > 0) {
    message("observed variables without a sigma are left out of the likelihood: ",
            paste(first$unused, collapse = ", "))
  }
  labels <- ifelse(first$species == "", first$input, paste0(first$input, ":", first$species))
  last <- new.env()
  value <- function(par) {
    key <- as.double(par)
    if (!identical(last$key, key)) {
      last$key <- key
      last$g <- eval_at(key)
    }
    last$g
  }
  par <- stats::setNames(first$start, labels)
  list(
    par = par,
    loglik = function(par) value(par)$value,
    gradient = function(par) stats::setNames(value(par)$gradient, labels),
    fn = function(par) -value(par)$value,
    gr = function(par) -value(par)$gradient
  )
}

#' @title The built-in example stand
#'
#' @description A Norway spruce stand (Picea abies), 30 years old in 2000, simulated 2000-01 to 2029-12 with a
#' mean-year climate, thinned at 40 and 50 years: the stand of \code{threepg example}.
#' @return A list of r3PG's inputs: data frames \code{site}, \code{species}, \code{climate},
#' \code{thinning}, \code{parameters}, and the named list \code{settings}.
#' @examples
#' ex <- example_stand()
#' ex$site
#' str(ex$climate)
#' @export
example_stand <- function() {
  tabs <- .rust(function() .Call(wrap__threepg_example))
  settings <- tabs$settings
  tabs$settings <- NULL
  out <- lapply(tabs, function(t) as.data.frame(t, stringsAsFactors = FALSE, check.names = FALSE))
  out$settings <- stats::setNames(as.list(as.integer(settings$value)), settings$setting)
  out
}

#' @title Reads an r3PG table from a CSV file, its numbers exactly
#'
#' @description Reads a comma-separated table with threepg's reader: numbers are parsed correctly rounded (R's
#' \code{read.csv} may be one unit in the last place off for some 16-17 digit values), empty
#' cells and \code{NA} are NA, \code{NaN} is NaN; a column with any text is character. Column
#' names are kept as written.
#' @param file path of the CSV file.
#' @return A data.frame.
#' @examples
#' f <- tempfile(fileext = ".csv")
#' writeLines(c("parameter,Picea abies", "alphaCx,0.06", "pFS20,NA"), f)
#' read_3PG_table(f)
#' @export
read_3PG_table <- function(file) {
  file <- path.expand(as.character(file))
  t <- .rust(function() .Call(wrap__threepg_read_csv, file))
  as.data.frame(t, stringsAsFactors = FALSE, check.names = FALSE)
}
