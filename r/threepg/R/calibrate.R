# Calibration of a stand's (or several stands') parameters against observations
# (threepg-stand-calibration, as `threepg calibrate` runs it): the options go to Rust as one
# list, the results come back as columns.

# A stand for the Rust side: its label, its tables and its observations.
.stand <- function(label, site, species, climate, thinning = NULL, parameters = NULL, size_dist = NULL,
                   settings = list(), observations) {
  if (missing(observations) || is.null(observations)) {
    stop(sprintf("stands: stand `%s` has no observations", label), call. = FALSE)
  }
  list(label = label, tables = .tables(site, species, climate, thinning, parameters, size_dist, settings),
       observations = .columns(observations, "observations"))
}

# The prior tables, one data frame or a list of them joined in order (as the command line's
# --priors A,B), as one data frame.
.priors <- function(priors) {
  if (is.data.frame(priors)) return(priors)
  if (!is.list(priors) || length(priors) == 0 || !all(vapply(priors, is.data.frame, TRUE))) {
    stop("priors: a data frame param_name, default, min, max[, mean, sd], or a list of them, is needed", call. = FALSE)
  }
  cols <- unique(unlist(lapply(priors, names)))
  filled <- lapply(priors, function(p) {
    for (c in setdiff(cols, names(p))) p[[c]] <- NA
    p[cols]
  })
  do.call(rbind, filled)
}

#' @title Calibrate 3-PG parameters against observations: a point estimate or posterior draws
#'
#' @description Fits the parameters of a prior table to the observations of a stand (or of several stands
#' sharing the parameters) by the Gaussian log-likelihood with exact gradients: a maximum a
#' posteriori or maximum likelihood estimate by L-BFGS or Adam from one or many starts, or
#' posterior draws by the no-U-turn sampler (NUTS) or differential-evolution MCMC (DEzs, as
#' BayesianTools' \code{DEzs}). The same computation, results and notes as
#' \code{threepg calibrate} (threepg's docs/calibration.md); runs use all cores.
#' @param site,species,climate,thinning,parameters,size_dist,settings,first_call,correct as for
#'   \code{\link{run_3PG}}: the (first) stand.
#' @param observations data frame \code{date} (\code{"YYYY-MM"}), optional \code{species}, one
#'   column per observed output variable (NA = not observed), as r3PG's vignette's
#'   \code{observ_solling.csv}.
#' @param priors data frame \code{param_name, default, min, max[, mean, sd]} (the vignette's
#'   \code{param_solling.csv} and \code{error_solling.csv}), or a list of such data frames joined
#'   in order: a row with a range is calibrated (a uniform prior, or a normal with \code{mean} and
#'   \code{sd} truncated to the range), a row without one is fixed at its default.
#'   \code{err_VARIABLE} rows are the error standard deviations; their ranges must lie above 0.
#' @param method \code{"lbfgs"} or \code{"adam"} (point estimates), \code{"nuts"} or
#'   \code{"dezs"} (posterior draws).
#' @param calibrate names of the rows to calibrate (default: every row with a range); the others
#'   are fixed at their defaults.
#' @param sigma named vector of standard deviations of observed variables without an
#'   \code{err_} row.
#' @param ignore_outside leave out observations outside the simulated months (with a message)
#'   instead of an error.
#' @param stands more stands calibrated with the same parameters: a named list, each a list of
#'   \code{site, species, climate} (and optionally \code{thinning, parameters, size_dist,
#'   settings}) and \code{observations}. Their names label them.
#' @param label the label of the first stand.
#' @param sigmas with several stands: one error sigma per observed variable for all of them, or
#'   one per stand (the \code{err_} rows copied as \code{err_VARIABLE@@LABEL}).
#' @param estimate optimisers: maximum a posteriori (\code{"map"}) or maximum likelihood within
#'   the ranges (\code{"mle"}).
#' @param starts,start optimisers: the number of starts, run in parallel; the first at the centre
#'   of every range or at the defaults, the others drawn from the prior.
#' @param iterations optimiser steps (adam 10000, lbfgs 2000) or DEzs generations (10000).
#' @param learning_rate,gradient_tolerance,relative_tolerance optimisers: Adam's step length
#'   (logit coordinates of the ranges); stop when the gradient norm is at most
#'   \code{gradient_tolerance} or when the objective (L-BFGS: the best so far) changed by at
#'   most \code{relative_tolerance}, relative, over each of the last 20 iterations (default
#'   \code{NULL}: 1e-8 for L-BFGS, never for Adam).
#' @param chains samplers: chains (nuts 4, dezs 3).
#' @param tune,draws NUTS: tuning draws and kept draws per chain.
#' @param init samplers: where the chains (and DEzs's archive) start: prior draws, or draws of
#'   the Laplace approximation at the posterior's mode (found by L-BFGS from the centre).
#' @param mass_matrix NUTS: the mass matrix adapted in tuning, diagonal or diagonal plus low rank
#'   (for strongly correlated parameters).
#' @param burnin DEzs: generations not kept (default: half, or the burn-in of the checkpoint
#'   resumed).
#' @param thin DEzs: keep the draws of every \code{thin}-th generation after the burn-in.
#' @param seed the seed of every random stream: the same seed gives the same result on any machine
#'   and thread count.
#' @param checkpoint,checkpoint_every DEzs: a file where the sampler's state is written every
#'   \code{checkpoint_every} generations and at the end, and resumed from when it exists (the draws
#'   are those of an uninterrupted run).
#' @param math \code{"exact"} (every run bit for bit as r3PG) or \code{"fast"} (vector
#'   exp/log/pow for DEzs's batches, within 1e-12; gradients are always exact).
#' @param allow_outside_defaults accept a prior whose default lies outside its range (a warning;
#'   such a default cannot be a start).
#' @return For the optimisers a list of class \code{threepg_estimate}: \code{estimate} (data frame
#' \code{parameter, estimate, start, min, max, loglik_gradient}), \code{starts} (every start's
#' \code{objective, loglik, iterations, evaluations, stop} and optimum), \code{best_start},
#' \code{value} (the maximised log posterior or log-likelihood), \code{loglik}, \code{iterations},
#' \code{stop}, \code{evaluations}, \code{rmse} (data frame \code{variable, start, estimate, n}: the
#' root mean square error at the first start and at the estimate) and \code{not_identified}
#' (parameters whose likelihood gradient is exactly zero at the start and the estimate).
#'
#' For the samplers a list of class \code{threepg_posterior}: \code{draws} (data frame
#' \code{chain, draw}, one column per parameter, \code{lp} and the sampler's statistics),
#' \code{summary} (as \code{arviz.summary}: mean, sd, 94\% HDI, MCSE, bulk and tail ESS,
#' rank-normalised split R-hat), \code{evaluations}, \code{divergences} (NUTS, per chain) or
#' \code{acceptance_rate} (DEzs), \code{best} (the draw with the highest log density), \code{rmse}
#' (at the centre of the ranges and at the best draw) and \code{not_identified}. A DEzs run whose
#' generations all lie in the burn-in returns NULL with a message (resume it from its checkpoint).
#'
#' A run cannot be interrupted from R once it has started: size \code{iterations} or
#' \code{draws} to the time at hand.
#' @examples
#' ex <- example_stand()
#' obs <- data.frame(date = c("2005-12", "2010-12", "2020-12"), biom_stem = c(150, 135, 180))
#' priors <- data.frame(param_name = c("alphaCx", "err_biom_stem"), default = c(0.05, 5),
#'                      min = c(0.03, 1), max = c(0.07, 20))
#' fit <- calibrate_3PG(ex$site, ex$species, ex$climate, ex$thinning, ex$parameters,
#'                      settings = ex$settings, observations = obs, priors = priors)
#' fit$estimate
#' post <- calibrate_3PG(ex$site, ex$species, ex$climate, ex$thinning, ex$parameters,
#'                       settings = ex$settings, observations = obs, priors = priors,
#'                       method = "dezs", iterations = 300)
#' post$summary
#' @export
calibrate_3PG <- function(site, species, climate, thinning = NULL, parameters = NULL, size_dist = NULL,
                          settings = list(), observations, priors,
                          method = c("lbfgs", "adam", "nuts", "dezs"), calibrate = NULL,
                          sigma = NULL, ignore_outside = FALSE, stands = NULL, label = "stand",
                          sigmas = c("shared", "per_stand"), estimate = c("map", "mle"),
                          starts = 1, start = c("centre", "defaults"), iterations = NULL,
                          learning_rate = 1e-3, gradient_tolerance = 1e-6, relative_tolerance = NULL,
                          chains = NULL, tune = 1000, draws = 1000, mass_matrix = c("diag", "low-rank"),
                          init = c("prior", "laplace"), burnin = NULL, thin = 1, seed = 0,
                          checkpoint = NULL, checkpoint_every = 1000, math = c("exact", "fast"),
                          allow_outside_defaults = FALSE, first_call = FALSE, correct = NULL) {
  method <- match.arg(method)
  sigmas <- match.arg(sigmas)
  estimate <- match.arg(estimate)
  start <- match.arg(start)
  math <- match.arg(math)
  mass_matrix <- match.arg(mass_matrix)
  init <- match.arg(init)
  if (missing(observations)) stop("observations: a data frame date, [species,] VARIABLE... is needed", call. = FALSE)
  if (missing(priors)) stop("priors: a data frame param_name, default, min, max[, mean, sd] is needed", call. = FALSE)
  if (!is.character(label) || length(label) != 1 || is.na(label) || label == "") {
    stop("label: one text is needed", call. = FALSE)
  }
  all_stands <- list(.stand(label, site, species, climate, thinning, parameters, size_dist, settings, observations))
  if (!is.null(stands)) {
    if (!is.list(stands) || is.null(names(stands)) || any(names(stands) == "")) {
      stop("stands: a named list of stands is needed, each a list of site, species, climate, ..., observations",
           call. = FALSE)
    }
    for (nm in names(stands)) {
      s <- stands[[nm]]
      if (!is.list(s) || is.data.frame(s)) stop(sprintf("stands: `%s` is not a list of tables", nm), call. = FALSE)
      unknown <- setdiff(names(s), c("site", "species", "climate", "thinning", "parameters", "size_dist",
                                      "settings", "observations"))
      if (length(unknown) > 0) {
        stop(sprintf("stands: `%s` has unknown parts: %s", nm, paste(unknown, collapse = ", ")), call. = FALSE)
      }
      all_stands[[length(all_stands) + 1]] <- do.call(.stand, c(list(label = nm), s))
    }
  }
  sigma <- .sigma(sigma)
  if (!is.null(checkpoint) && method != "dezs") {
    stop("checkpoint: only the DEzs sampler writes checkpoints (the long runs)", call. = FALSE)
  }
  if (!is.null(checkpoint)) checkpoint <- path.expand(as.character(checkpoint))
  options <- list(
    method = method, calibrate = if (is.null(calibrate)) NULL else as.character(calibrate),
    sigma_names = as.character(names(sigma)), sigma_values = as.double(sigma),
    ignore_outside = isTRUE(ignore_outside), sigmas = sigmas, estimate = estimate,
    starts = .number(starts, "starts"), start = start, iterations = .number(iterations, "iterations"),
    learning_rate = .number(learning_rate, "learning_rate"),
    gradient_tolerance = .number(gradient_tolerance, "gradient_tolerance"),
    relative_tolerance = .number(relative_tolerance, "relative_tolerance"),
    chains = .number(chains, "chains"), tune = .number(tune, "tune"), draws = .number(draws, "draws"),
    mass_matrix = mass_matrix, init = init,
    burnin = .number(burnin, "burnin"), thin = .number(thin, "thin"), seed = .number(seed, "seed"), checkpoint = checkpoint,
    checkpoint_every = .number(checkpoint_every, "checkpoint_every"), math = math,
    allow_outside_defaults = isTRUE(allow_outside_defaults), first_call = isTRUE(first_call),
    correct = .correct(correct)
  )
  out <- .rust(function() .Call(wrap__threepg_calibrate, all_stands, .columns(.priors(priors), "priors"), options))
  .warn(out$warnings)
  .note(out$notes)
  r <- out$result
  if (is.null(r)) return(invisible(NULL))
  r <- r[!vapply(r, is.null, TRUE)]
  frame <- function(x) as.data.frame(x, stringsAsFactors = FALSE, check.names = FALSE)
  for (part in intersect(c("estimate", "starts", "rmse", "draws", "summary"), names(r))) r[[part]] <- frame(r[[part]])
  sampled <- !is.null(r[["draws"]])
  if (sampled) names(r[["best"]]) <- r[["summary"]]$parameter
  if (length(r[["not_identified"]]) > 0) {
    message("note: not identified by the observations (zero likelihood gradient at the ",
            if (sampled) "centre and at the best draw" else "start and at the estimate", "): ",
            paste(r[["not_identified"]], collapse = ", "))
  }
  class(r) <- c(if (sampled) "threepg_posterior" else "threepg_estimate", "list")
  r
}

# (a print method, registered in NAMESPACE by roxygen)
#' @export
#' @noRd
print.threepg_estimate <- function(x, ...) {
  cat(sprintf("threepg calibration (%s): log-likelihood %.6f at the best of %d start(s), %d iterations, stopped by %s\n",
              x$method, x$loglik, nrow(x$starts), x$iterations, x$stop))
  print(x$estimate[c("parameter", "estimate", "min", "max")], row.names = FALSE)
  invisible(x)
}

# (a print method, registered in NAMESPACE by roxygen)
#' @export
#' @noRd
print.threepg_posterior <- function(x, ...) {
  cat(sprintf("threepg calibration (%s): %d chains x %d draws, %.0f evaluations\n", x$method,
              length(unique(x$draws$chain)), sum(x$draws$chain == 1), x$evaluations))
  print(x$summary, row.names = FALSE)
  invisible(x)
}
