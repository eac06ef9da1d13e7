library(testthat)
library(threepg)

test_check("threepg")
