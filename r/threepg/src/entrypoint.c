// The routine R calls when it loads the package: it registers the Rust functions (extendr).
void R_init_threepg_extendr(void *dll);

void R_init_threepg(void *dll) {
    R_init_threepg_extendr(dll);
}
