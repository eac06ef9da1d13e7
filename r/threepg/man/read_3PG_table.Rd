\name{read_3PG_table}
\alias{read_3PG_table}
\title{Reads an r3PG table from a CSV file, its numbers exactly}
\description{
Reads a comma-separated table with threepg's reader: numbers are parsed correctly rounded (R's
\code{read.csv} may be one unit in the last place off for some 16-17 digit values), empty
cells and \code{NA} are NA, \code{NaN} is NaN; a column with any text is character. Column
names are kept as written.
}
\usage{read_3PG_table(file)}
\arguments{\item{file}{path of the CSV file.}}
\value{A data.frame.}
\examples{
f <- tempfile(fileext = ".csv")
writeLines(c("parameter,Picea abies", "alphaCx,0.06", "pFS20,NA"), f)
read_3PG_table(f)
}
