\name{loglik_3PG}
\alias{loglik_3PG}
\title{The Gaussian log-likelihood of observations, with its exact gradient, for optim()}
\description{
Builds the log-likelihood of observations (as the r3PG vignette defines it: independent
Gaussian errors with one standard deviation per observed variable) as a function of the
inputs named in \code{wrt}, with its exact gradient. \code{fn} and \code{gr} are the negative
log-likelihood and its gradient, ready for \code{optim(par, fn, gr, method = "L-BFGS-B")}.
}
\usage{
loglik_3PG(site, species, climate, thinning = NULL, parameters = NULL, size_dist = NULL,
           settings = list(), observations, sigma, wrt, mode = c("reverse", "forward"),
           first_call = FALSE, correct = NULL)
}
\arguments{
\item{site, species, climate, thinning, parameters, size_dist, settings, first_call, correct}{as for
  \code{\link{run_3PG}}.}
\item{observations}{data frame with \code{date} (\code{"YYYY-MM"}), optionally
  \code{species}, and one column per output variable (NA = not observed).}
\item{sigma}{named numeric vector of standard deviations, e.g. \code{c(dbh = 1)}; observed
  variables without one are left out (with a message).}
\item{wrt}{the inputs to vary, as for \code{\link{grad_3PG}}; \code{"sigma:dbh"} varies a
  standard deviation.}
\item{mode}{\code{"reverse"} (a tape, one sweep; the default, as on the command line) or \code{"forward"} (dual numbers).}
}
\value{A list: \code{par} (the stand's values of the \code{wrt} inputs, named),
\code{loglik(par)} and \code{gradient(par)} (the log-likelihood and its gradient),
\code{fn(par)} and \code{gr(par)} (their negatives, for minimisers). Values and gradients of
one \code{par} are computed once and shared by the four functions.}
\examples{
ex <- example_stand()
obs <- data.frame(date = c("2010-12", "2020-12"), dbh = c(24, 30))
ll <- loglik_3PG(ex$site, ex$species, ex$climate, ex$thinning, ex$parameters,
                 observations = obs, sigma = c(dbh = 1), wrt = c("alphaCx", "sigma:dbh"))
ll$loglik(ll$par)
fit <- optim(ll$par, ll$fn, ll$gr, method = "L-BFGS-B",
             lower = c(0.01, 0.1), upper = c(0.1, 10), control = list(maxit = 20))
fit$par
}
