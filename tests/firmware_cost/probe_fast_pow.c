/* probe_fast_pow.c: deco_fast_powf of firmware/decotune_estimators.c (static there) exposed for
 * cost_probe.c's sweeps and in-situ timings in a build with DECO_FAST_POW; the file's public
 * functions are renamed so that it links beside the measured build. */
#ifndef DECO_FAST_POW
#define DECO_FAST_POW 1
#endif
#define deco_corrector_init fast_pow_corrector_init
#define deco_observer_init fast_pow_observer_init
#define deco_corrector_step fast_pow_corrector_step
#define deco_observer_step fast_pow_observer_step
#include "decotune_estimators.c"

float probe_fast_powf(float x, float a);
float probe_fast_powf(float x, float a) { return deco_fast_powf(x, a); }
