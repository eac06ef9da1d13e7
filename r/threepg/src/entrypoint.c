// The routine R calls when it loads the package: it registers the Rust functions (extendr) and
// the compact text columns' ALTREP class (coded_strings.c).
#include <R_ext/Rdynload.h>

void R_init_threepg_extendr(void *dll);
void threepg_init_coded_strings(DllInfo *dll);

void R_init_threepg(DllInfo *dll) {
    R_init_threepg_extendr(dll);
    threepg_init_coded_strings(dll);
}
