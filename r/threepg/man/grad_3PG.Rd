\name{grad_3PG}
\alias{grad_3PG}
\title{Exact gradient of one 3-PG output}
\description{
The value of one output at one month and its exact derivatives (forward-mode dual numbers or
a reverse-mode tape) with respect to parameters, initial stocks, site values, thinning and
climate inputs. The same computation and the same table as \code{threepg gradient}.
}
\usage{
grad_3PG(site, species, climate, thinning = NULL, parameters = NULL, size_dist = NULL,
         settings = list(), wrt, objective = "variable:biom_stem@last",
         mode = c("reverse", "forward"), first_call = FALSE, correct = NULL)
}
\arguments{
\item{site, species, climate, thinning, parameters, size_dist, settings, first_call, correct}{as for
  \code{\link{run_3PG}}.}
\item{wrt}{character vector of inputs: parameter names (\code{"alphaCx"}, or
  \code{"alphaCx:SPECIES"}), \code{"initial:biom_stem"}, \code{"site:asw_i"},
  \code{"climate:tmp_ave:12"}, \code{"size_dist:Dscale0:SPECIES"}, \code{"thinning:..."}.}
\item{objective}{\code{"variable:NAME[:SPECIES]@last"} (or \code{@first},
  \code{@YYYY-MM}).}
\item{mode}{\code{"reverse"} (a tape, one sweep; the default, as on the command line) or \code{"forward"} (dual numbers).}
}
\value{A data.frame \code{input}, \code{species}, \code{value}: the row \code{objective} holds
the objective's value, then one row per input with its derivative (\code{species} empty for
inputs of no species). A NaN objective has NaN derivatives.}
\examples{
ex <- example_stand()
grad_3PG(ex$site, ex$species, ex$climate, ex$thinning, ex$parameters,
         wrt = c("alphaCx", "pFS20", "initial:biom_stem"), objective = "variable:biom_stem@last")
}
