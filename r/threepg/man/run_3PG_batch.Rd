\name{run_3PG_batch}
\alias{run_3PG_batch}
\title{Many 3-PG runs of one stand with other parameter values}
\description{
Runs the stand once per parameter set, on SIMD lanes and all cores, keeping only the chosen
variables at the chosen months. Every run equals \code{run_3PG} with the same parameters, bit
for bit.
}
\usage{
run_3PG_batch(site, species, climate, thinning = NULL, parameters = NULL, size_dist = NULL,
              settings = list(), parameter_sets, variables, at = "last", first_call = FALSE, correct = NULL)
}
\arguments{
\item{site, species, climate, thinning, parameters, size_dist, settings, first_call, correct}{as for
  \code{\link{run_3PG}}: the base stand.}
\item{parameter_sets}{data frame with an optional \code{run} id column, an optional
  \code{species} column (then one row per run and species), and one column per parameter by
  r3PG name (\code{alphaCx}, or \code{alphaCx:SPECIES} for one species); NA keeps the stand's
  value. Errors name the row as a spreadsheet does (the header is row 1, the first set row 2),
  as the command line does for the same table.}
\item{variables}{character vector of output variables (r3PG names).}
\item{at}{character vector of months: \code{"last"}, \code{"first"} or \code{"YYYY-MM"}.}
}
\value{A data.frame \code{run} (character), \code{species}, \code{variable}, \code{date}
(Date), \code{value}; masked cells are left out.}
\examples{
ex <- example_stand()
sets <- data.frame(run = c("low", "mid", "high"), alphaCx = c(0.04, 0.05, 0.06))
run_3PG_batch(ex$site, ex$species, ex$climate, ex$thinning, ex$parameters,
              parameter_sets = sets, variables = c("biom_stem", "dbh"), at = c("2010-12", "last"))
}
