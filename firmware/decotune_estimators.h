/* decotune_estimators.h: reference C99 implementation of the discrete-time signal corrector
 * (eq. 13) and uncertainty observer (eq. 14) of X. Wang, "Signal corrector and decoupling
 * estimations for UAV control", as decotune simulates and tunes them.
 *
 * float only (no double: on AVR double is float), no dynamic memory, no I/O. The algorithms are
 * those of decotune's engine (engine/src/estimators.cpp) evaluated in float:
 *   DECO_FORWARD_EULER  x+ = x + dt f(x)
 *   DECO_RK4            classical RK4, inputs held over the step
 *   DECO_SEMI_IMPLICIT  backward Euler in the estimator state, inputs held: one scalar monotone
 *                       equation per estimator, solved by Newton's method held to the interval
 *                       that keeps a proved bound (docs/theory.md 4.2.1): at most 47 powf per
 *                       corrector step (48 where dt is not ts) and 23 per observer step,
 *                       whatever the input, under any optimisation level or FMA contraction
 *                       (the corrector in t = Q(z) where |z| < z*)
 * The measurements (y1, y2) and the known input h are held over the step (zero-order hold).
 *
 * Units: a channel's position in m (or rad), time in s. Fill a params struct with the
 * initialiser macros of the header `decotune export --format c-header` writes
 * (DECO_X_CORRECTOR, ...), whose derived constants are computed in double and rounded once, or
 * at run time with deco_corrector_init() / deco_observer_init(). A zero-initialised state
 * (= {0}) is a valid start: every estimate 0, no flag.
 *
 * dt and Ts: the step takes its length dt as an argument. Every derived constant but z* is
 * independent of the sample period; z* = (alpha_c Ts c2)^(1/(1 - alpha_c)) is precomputed for the
 * params' ts, and a semi-implicit corrector step whose dt differs from ts computes it from dt
 * (one powf more), so every dt gives exactly the engine's algorithm at that dt. The tuning and the
 * checks of decotune, however, hold for the exported Ts only.
 *
 * Non-finite input: a step whose y1, y2, h or dt is NaN or infinite (or dt <= 0) leaves the
 * estimates unchanged and sets DECO_FLAG_BAD_INPUT in state->flags; a step whose result would
 * not be finite (overflow) leaves them unchanged and sets DECO_FLAG_OVERFLOW. Flags stay set
 * until the caller clears them.
 */
#ifndef DECOTUNE_ESTIMATORS_H
#define DECOTUNE_ESTIMATORS_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Discretisations (the `scheme` field of both params structs). */
#define DECO_FORWARD_EULER 0u
#define DECO_RK4 1u
#define DECO_SEMI_IMPLICIT 2u

/* Bits of the `flags` field of both state structs. */
#define DECO_FLAG_BAD_INPUT 0x01u /* a step got a non-finite input or dt <= 0 and was skipped */
#define DECO_FLAG_OVERFLOW 0x02u  /* a step's result was not finite and was discarded */

/* Signal corrector, eq. (13), written as
 *   xh1' = xh2,  xh2' = -c1 sig(xh1 - y1, rho) - c2 sig(xh2 - y2, alpha_c),
 *   rho = alpha_c/(2 - alpha_c), c1 = k1 eps_c^(rho - 3), c2 = k2 eps_c^-3.
 * Fields in initialiser order. */
typedef struct {
  float k1;        /* position-error gain (m^(1-rho)/s^2), informational */
  float k2;        /* velocity-error gain (m^(1-alpha_c) s^(alpha_c-2)), informational */
  float alpha_c;   /* fractional exponent, [0, 1] */
  float eps_c;     /* time-scale parameter, > 0, informational */
  float rho;       /* alpha_c / (2 - alpha_c) */
  float c1;        /* k1 eps_c^(rho - 3) */
  float c2;        /* k2 eps_c^-3 */
  float inv_alpha; /* 1 / alpha_c (0 when alpha_c = 0) */
  float z_exp;     /* 1 / (1 - alpha_c) (0 when alpha_c >= 1) */
  float ts;        /* the sample period z_star is computed for (s) */
  float z_star;    /* (alpha_c ts c2)^(1/(1 - alpha_c)) (m/s), where the velocity term's slope
                      ts c2 alpha_c |z|^(alpha_c - 1) is 1; 0 unless 0 < alpha_c < 1 */
  uint8_t scheme;  /* DECO_FORWARD_EULER, DECO_RK4 or DECO_SEMI_IMPLICIT */
} deco_corrector_params_t;

/* Uncertainty observer, eq. (14), written as
 *   xh3' = xh4 - d4 sig(e, p) + h,  xh4' = -d3 sig(e, alpha_o),  e = xh3 - y2,
 *   d4 = k4/eps_o, d3 = k3/eps_o^2, p = (alpha_o + 1)/2 (|e|^p = sqrtf(|e| |e|^alpha_o)).
 * Fields in initialiser order. */
typedef struct {
  float k3;       /* uncertainty-estimate gain, informational */
  float k4;       /* velocity-error gain, informational */
  float alpha_o;  /* fractional exponent, [0, 1] */
  float eps_o;    /* time-scale parameter, > 0, informational */
  float d3;       /* k3 / eps_o^2 */
  float d4;       /* k4 / eps_o */
  float p;        /* (alpha_o + 1) / 2 */
  uint8_t scheme; /* DECO_FORWARD_EULER, DECO_RK4 or DECO_SEMI_IMPLICIT */
} deco_observer_params_t;

typedef struct {
  float x1;      /* xh1, the corrected position (m) */
  float x2;      /* xh2, the corrected velocity (m/s) */
  uint8_t flags; /* DECO_FLAG_* */
} deco_corrector_state_t;

typedef struct {
  float x3;      /* xh3, the observer's velocity (m/s) */
  float x4;      /* xh4, the estimated uncertainty sigma (m/s^2) */
  uint8_t flags; /* DECO_FLAG_* */
} deco_observer_state_t;

/* Zero states as initialisers that C99 and C++ both take without a warning (in C, `= {0}` is
 * the same). */
#define DECO_CORRECTOR_STATE_INIT \
  { 0.0f, 0.0f, 0u }
#define DECO_OBSERVER_STATE_INIT \
  { 0.0f, 0.0f, 0u }

/* Fills *p from the paper's parameters, computing the derived constants in float (the exported
 * initialisers are more accurate: computed in double, rounded once). ts: the sample period
 * the step is mostly called with (s). */
void deco_corrector_init(deco_corrector_params_t* p, float k1, float k2, float alpha_c, float eps_c,
                         float ts, uint8_t scheme);
void deco_observer_init(deco_observer_params_t* p, float k3, float k4, float alpha_o, float eps_o,
                        uint8_t scheme);

/* One step of length dt (s) with y1 (m), y2 (m/s) held over it. */
void deco_corrector_step(const deco_corrector_params_t* p, deco_corrector_state_t* s, float y1,
                         float y2, float dt);
/* One step of length dt (s) with y2 (m/s) and the known input h (m/s^2) held over it. */
void deco_observer_step(const deco_observer_params_t* p, deco_observer_state_t* s, float y2,
                        float h, float dt);

#ifdef __cplusplus
}
#endif

#endif /* DECOTUNE_ESTIMATORS_H */
