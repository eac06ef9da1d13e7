\name{run_3PG}
\alias{run_3PG}
\title{Runs a 3-PG simulation, as r3PG's run_3PG does}
\description{
Runs the 3-PGpjs or 3-PGmix model on one stand and returns what r3PG 0.1.7's
\code{run_3PG} returns, computed bit for bit as r3PG computes it (by the Rust library
threepg). An r3PG script changes only its \code{library()} line.
}
\usage{
run_3PG(site, species, climate, thinning = NULL, parameters = NULL, size_dist = NULL,
        settings = list(), check_input = TRUE, df_out = TRUE, first_call = FALSE,
        correct = NULL)
}
\arguments{
\item{site}{data frame, one row: \code{latitude, altitude, soil_class, asw_i, asw_min,
  asw_max, from, to} (\code{from}, \code{to} as \code{"YYYY-MM"}, or Dates).}
\item{species}{data frame, one row per species or cohort: \code{species, planted, fertility,
  stems_n, biom_stem, biom_root, biom_foliage}.}
\item{climate}{data frame of monthly climate: \code{year, month, tmp_min, tmp_max, prcp, srad,
  frost_days} and optionally \code{tmp_ave, vpd_day, co2, d13catm}; 12 rows without
  \code{year} are a mean year, repeated.}
\item{thinning}{\code{NULL} or a data frame \code{species, age, stems_n, stem, root, foliage}.}
\item{parameters}{\code{NULL} or a data frame whose first column names the parameters and
  with one column per species; parameters not given take r3PG's defaults, NA cells are NA.}
\item{size_dist}{\code{NULL} or the same for the 30 Weibull coefficients (needed with
  \code{correct_bias = 1}).}
\item{settings}{named list of r3PG's settings (\code{light_model, transp_model, phys_model,
  height_model, correct_bias, calculate_d13c}); those not given take r3PG's defaults.}
\item{check_input}{kept for r3PG's signature: the inputs are always checked and prepared
  (r3PG's \code{prepare_input}, with stricter checks), since the model needs prepared inputs.}
\item{df_out}{\code{TRUE}: the long data frame; \code{FALSE}: the 4-D array.}
\item{first_call}{\code{TRUE} reproduces r3PG's very first call in an R session, which
  differs with \code{correct_bias = 1} (see the package documentation).}
\item{correct}{\code{NULL} (r3PG's behaviour), \code{"all"} or a character vector of the
  corrections of r3PG's behaviours to turn on, such as \code{c("D1", "D7")} (threepg's
  docs/r3pg-differences.md lists them; the command line's \code{--correct}). With any
  correction on the results are no longer r3PG's, and a message says so.}
}
\value{
With \code{df_out = TRUE} a data.frame with columns \code{date} (Date, last day of the month),
\code{species}, \code{group}, \code{variable} (character) and \code{value} (numeric): every
cell of the array that is not NA or NaN, months fastest, then species, groups and slots, with
the array positions as row names, as r3PG builds it. With \code{df_out = FALSE} the numeric
array \code{[month, species, group_id, variable_id]} of dimensions \code{c(months, species, 10,
15)}: unused slots 0, all slots of a cohort NA in months where it is not planted yet or has no
trees. Month 1 is the initial state.

Input errors are R errors whose message names the table (the argument), the row (as R
numbers the rows of the data frame) and the column; warnings (implausible values) are R
warnings.
}
\seealso{\code{\link{run_3PG_batch}}, \code{\link{grad_3PG}}, \code{\link{example_stand}}}
\examples{
ex <- example_stand()
out <- run_3PG(ex$site, ex$species, ex$climate, ex$thinning, ex$parameters,
               settings = ex$settings)
head(out)
out[out$variable == "biom_stem" & format(out$date, "\%m") == "12", ][1:3, ]
a <- run_3PG(ex$site, ex$species, ex$climate, ex$thinning, ex$parameters, df_out = FALSE)
dim(a)
a[360, 1, 4, ]
}
