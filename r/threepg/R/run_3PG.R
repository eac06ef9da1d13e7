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

#' Runs a 3-PG simulation as r3PG's run_3PG does.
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

#' Many runs of one stand with other parameter values.
run_3PG_batch <- function(site, species, climate, thinning = NULL, parameters = NULL, size_dist = NULL,
                          settings = list(), parameter_sets, variables, at = "last", first_call = FALSE,
                          correct = NULL) {
  tables <- .tables(site, species, climate, thinning, parameters, size_dist, settings)
  sets <- .columns(parameter_sets, "parameter_sets")
  out <- .rust(function() .Call(wrap__threepg_batch, tables, sets, as.character(variables),
                                as.character(at), isTRUE(first_call), .correct(correct)))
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

#' The value and exact gradient of one output.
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

#' The Gaussian log-likelihood of observations, with its gradient, for optim().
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

#' The built-in example stand (Norway spruce) as r3PG's input tables.
example_stand <- function() {
  tabs <- .rust(function() .Call(wrap__threepg_example))
  settings <- tabs$settings
  tabs$settings <- NULL
  out <- lapply(tabs, function(t) as.data.frame(t, stringsAsFactors = FALSE, check.names = FALSE))
  out$settings <- stats::setNames(as.list(as.integer(settings$value)), settings$setting)
  out
}

#' Reads an r3PG input table from a CSV file, numbers exactly.
read_3PG_table <- function(file) {
  file <- path.expand(as.character(file))
  t <- .rust(function() .Call(wrap__threepg_read_csv, file))
  as.data.frame(t, stringsAsFactors = FALSE, check.names = FALSE)
}
