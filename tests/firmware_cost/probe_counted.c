/* probe_counted.c: firmware/decotune_estimators.c as it is, built a second time with its powf
 * (DECO_POWF) and sqrtf calls going through recording wrappers and its four functions renamed
 * counted_*, so cost_probe.c can learn the arguments of every powf and sqrtf a step makes. */
#include <math.h>

float probe_powf(float x, float a);
float probe_sqrtf(float x);

#define DECO_POWF probe_powf
#undef sqrtf
#define sqrtf probe_sqrtf
#define deco_corrector_init counted_corrector_init
#define deco_observer_init counted_observer_init
#define deco_corrector_step counted_corrector_step
#define deco_observer_step counted_observer_step
#include "decotune_estimators.c"
