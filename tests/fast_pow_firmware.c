/* The reference C implementation (firmware/decotune_estimators.c) built into decotune_tests twice
 * (tests/CMakeLists.txt): with powf, its functions renamed deco_test_libm_*, and with
 * DECO_FAST_POW, renamed deco_test_fast_*, so that tests/fast_pow_test.cpp can step both in one
 * process and call the power function each uses. */
#ifdef DECO_TEST_FAST_POW
#define DECO_FAST_POW 1
#define DECO_TEST_NAME(f) deco_test_fast_##f
#else
#define DECO_TEST_NAME(f) deco_test_libm_##f
#endif
#define deco_corrector_init DECO_TEST_NAME(corrector_init)
#define deco_observer_init DECO_TEST_NAME(observer_init)
#define deco_corrector_step DECO_TEST_NAME(corrector_step)
#define deco_observer_step DECO_TEST_NAME(observer_step)

#include "../firmware/decotune_estimators.c"

/* The power function the estimators of this build call: powf, or deco_fast_powf. */
float DECO_TEST_NAME(pow)(float x, float a);
float DECO_TEST_NAME(pow)(float x, float a) { return DECO_POWF(x, a); }
