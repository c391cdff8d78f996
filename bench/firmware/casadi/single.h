/* Forced before the CasADi-generated C (gcc -include) when casadi_real is float: its calls of
 * the double-precision functions become the float ones, as a firmware build for a
 * single-precision FPU needs (else every sin and cos would run in software double). */
#ifndef __ASSEMBLER__
#include <math.h>
#define sin(x) sinf(x)
#define cos(x) cosf(x)
#define sqrt(x) sqrtf(x)
#define fabs(x) fabsf(x)
#endif
