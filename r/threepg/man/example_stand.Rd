\name{example_stand}
\alias{example_stand}
\title{The built-in example stand}
\description{
A Norway spruce stand (Picea abies), 30 years old in 2000, simulated 2000-01 to 2029-12 with a
mean-year climate, thinned at 40 and 50 years: the stand of \code{threepg example}.
}
\usage{example_stand()}
\value{A list of r3PG's inputs: data frames \code{site}, \code{species}, \code{climate},
\code{thinning}, \code{parameters}, and the named list \code{settings}.}
\examples{
ex <- example_stand()
ex$site
str(ex$climate)
}
