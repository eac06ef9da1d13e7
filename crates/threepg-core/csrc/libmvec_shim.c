/* Scalar entry points to glibc's vector math library (libmvec), SSE2 variants.
 *
 * gfortran vectorises r3PG's 12-month solar tables (day length and solar zenith angle) and
 * calls libmvec's acos and atan there; threepg calls the same functions so that its results
 * are bitwise equal to r3PG's. Each call fills both lanes with the argument and returns lane 0
 * (libmvec's result of a lane does not depend on the other lane).
 *
 * Part of threepg, GPL-3.0-or-later.
 */
#include <emmintrin.h>

__m128d _ZGVbN2v_acos(__m128d);
__m128d _ZGVbN2v_atan(__m128d);

double threepg_libmvec_acos(double x) { return _mm_cvtsd_f64(_ZGVbN2v_acos(_mm_set1_pd(x))); }
double threepg_libmvec_atan(double x) { return _mm_cvtsd_f64(_ZGVbN2v_atan(_mm_set1_pd(x))); }
