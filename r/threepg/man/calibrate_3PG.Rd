\name{calibrate_3PG}
\alias{calibrate_3PG}
\alias{print.threepg_estimate}
\alias{print.threepg_posterior}
\title{Calibrate 3-PG parameters against observations: a point estimate or posterior draws}
\description{
Fits the parameters of a prior table to the observations of a stand (or of several stands
sharing the parameters) by the Gaussian log-likelihood with exact gradients: a maximum a
posteriori or maximum likelihood estimate by L-BFGS or Adam from one or many starts, or
posterior draws by the no-U-turn sampler (NUTS) or differential-evolution MCMC (DEzs, as
BayesianTools' \code{DEzs}). The same computation, results and notes as
\code{threepg calibrate} (threepg's docs/calibration.md); runs use all cores.
}
\usage{
calibrate_3PG(site, species, climate, thinning = NULL, parameters = NULL, size_dist = NULL,
              settings = list(), observations, priors,
              method = c("lbfgs", "adam", "nuts", "dezs"), calibrate = NULL,
              sigma = NULL, ignore_outside = FALSE, stands = NULL, label = "stand",
              sigmas = c("shared", "per_stand"), estimate = c("map", "mle"),
              starts = 1, start = c("centre", "defaults"), iterations = NULL,
              learning_rate = 1e-3, gradient_tolerance = 1e-6, relative_tolerance = 0,
              chains = NULL, tune = 1000, draws = 1000, burnin = NULL, seed = 0,
              checkpoint = NULL, checkpoint_every = 1000, math = c("exact", "fast"),
              allow_outside_defaults = FALSE, first_call = FALSE, correct = NULL)
}
\arguments{
\item{site, species, climate, thinning, parameters, size_dist, settings, first_call, correct}{as for
  \code{\link{run_3PG}}: the (first) stand.}
\item{observations}{data frame \code{date} (\code{"YYYY-MM"}), optional \code{species}, one
  column per observed output variable (NA = not observed), as r3PG's vignette's
  \code{observ_solling.csv}.}
\item{priors}{data frame \code{param_name, default, min, max[, mean, sd]} (the vignette's
  \code{param_solling.csv} and \code{error_solling.csv}), or a list of such data frames joined
  in order: a row with a range is calibrated (a uniform prior, or a normal with \code{mean} and
  \code{sd} truncated to the range), a row without one is fixed at its default.
  \code{err_VARIABLE} rows are the error standard deviations; their ranges must lie above 0.}
\item{method}{\code{"lbfgs"} or \code{"adam"} (point estimates), \code{"nuts"} or
  \code{"dezs"} (posterior draws).}
\item{calibrate}{names of the rows to calibrate (default: every row with a range); the others
  are fixed at their defaults.}
\item{sigma}{named vector of standard deviations of observed variables without an
  \code{err_} row.}
\item{ignore_outside}{leave out observations outside the simulated months (with a message)
  instead of an error.}
\item{stands}{more stands calibrated with the same parameters: a named list, each a list of
  \code{site, species, climate} (and optionally \code{thinning, parameters, size_dist,
  settings}) and \code{observations}. Their names label them.}
\item{label}{the label of the first stand.}
\item{sigmas}{with several stands: one error sigma per observed variable for all of them, or
  one per stand (the \code{err_} rows copied as \code{err_VARIABLE@LABEL}).}
\item{estimate}{optimisers: maximum a posteriori (\code{"map"}) or maximum likelihood within
  the ranges (\code{"mle"}).}
\item{starts, start}{optimisers: the number of starts, run in parallel; the first at the centre
  of every range or at the defaults, the others drawn from the prior.}
\item{iterations}{optimiser steps (adam 10000, lbfgs 500) or DEzs generations (10000).}
\item{learning_rate, gradient_tolerance, relative_tolerance}{optimisers: Adam's step length
  (logit coordinates of the ranges); stop when the gradient norm is at most
  \code{gradient_tolerance} or a step changes the objective by at most
  \code{relative_tolerance}, relative.}
\item{chains}{samplers: chains (nuts 4, dezs 3).}
\item{tune, draws}{NUTS: tuning draws and kept draws per chain.}
\item{burnin}{DEzs: generations not kept (default: half, or the burn-in of the checkpoint
  resumed).}
\item{seed}{the seed of every random stream: the same seed gives the same result on any machine
  and thread count.}
\item{checkpoint, checkpoint_every}{DEzs: a file where the sampler's state is written every
  \code{checkpoint_every} generations and at the end, and resumed from when it exists (the draws
  are those of an uninterrupted run).}
\item{math}{\code{"exact"} (every run bit for bit as r3PG) or \code{"fast"} (vector
  exp/log/pow for DEzs's batches, within 1e-12; gradients are always exact).}
\item{allow_outside_defaults}{accept a prior whose default lies outside its range (a warning;
  such a default cannot be a start).}
}
\value{
For the optimisers a list of class \code{threepg_estimate}: \code{estimate} (data frame
\code{parameter, estimate, start, min, max, loglik_gradient}), \code{starts} (every start's
\code{objective, loglik, iterations, evaluations, stop} and optimum), \code{best_start},
\code{value} (the maximised log posterior or log-likelihood), \code{loglik}, \code{iterations},
\code{stop}, \code{evaluations}, \code{rmse} (data frame \code{variable, start, estimate, n}: the
root mean square error at the first start and at the estimate) and \code{not_identified}
(parameters whose likelihood gradient is exactly zero at the start and the estimate).

For the samplers a list of class \code{threepg_posterior}: \code{draws} (data frame
\code{chain, draw}, one column per parameter, \code{lp} and the sampler's statistics),
\code{summary} (as \code{arviz.summary}: mean, sd, 94\% HDI, MCSE, bulk and tail ESS,
rank-normalised split R-hat), \code{evaluations}, \code{divergences} (NUTS, per chain) or
\code{acceptance_rate} (DEzs), \code{best} (the draw with the highest log density), \code{rmse}
(at the centre of the ranges and at the best draw) and \code{not_identified}. A DEzs run whose
generations all lie in the burn-in returns NULL with a message (resume it from its checkpoint).

A run cannot be interrupted from R once it has started: size \code{iterations} or
\code{draws} to the time at hand.
}
\examples{
ex <- example_stand()
obs <- data.frame(date = c("2005-12", "2010-12", "2020-12"), biom_stem = c(150, 135, 180))
priors <- data.frame(param_name = c("alphaCx", "err_biom_stem"), default = c(0.05, 5),
                     min = c(0.03, 1), max = c(0.07, 20))
fit <- calibrate_3PG(ex$site, ex$species, ex$climate, ex$thinning, ex$parameters,
                     settings = ex$settings, observations = obs, priors = priors)
fit$estimate
post <- calibrate_3PG(ex$site, ex$species, ex$climate, ex$thinning, ex$parameters,
                      settings = ex$settings, observations = obs, priors = priors,
                      method = "dezs", iterations = 300)
post$summary
}
