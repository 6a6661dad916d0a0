/* decotune_estimators.c: see decotune_estimators.h. The same algorithms as decotune's engine
 * (engine/src/estimators.cpp, docs/theory.md section 4), in float. */
#include "decotune_estimators.h"

#include <float.h>
#include <math.h>

/* The power function; a build may substitute its own (the host tests count the calls). */
#ifndef DECO_POWF
#ifdef DECO_FAST_POW
#define DECO_POWF deco_fast_powf /* defined in the block below */
#else
#define DECO_POWF powf
#endif
#endif

#ifdef DECO_FAST_POW
/* deco_fast_powf(x, a) = x^a without powf (docs/firmware.md section 2.2), for the estimators'
 * |x|^a with x > 0 finite (subnormal to FLT_MAX) and any finite a. On an 8-bit target every float
 * operation is a library call (on the ATmega2560 about 100 cycles an addition, 160 a
 * multiplication), so the work is done in 32-bit fixed point instead, where a multiply-add costs
 * about 120 and carries 8 bits more than float:
 *   x = m 2^e, m in [1, 2); m r = 1 + u, u in [0, 1/4), r one of 1, 13/16, 11/16, 5/8 (exact in
 *   integers); log2 m = u P(u) - log2 r, P of degree 5 (within 1.2e-9, over every m);
 *   y = a (e + log2 m) as an integer part n and a 32-bit fraction f, with a e exact, so that no
 *   precision is lost however large |y| (to 150) is; 2^y = 2^n (1 + f Q(f)), Q of degree 5
 *   (within 6.5e-9 relative); the mantissa rounded to 24 bits and 2^n put into the exponent
 *   field, subnormal results rounded, +inf above FLT_MAX and 0 below half the smallest subnormal,
 *   as powf gives them.
 * Relative error at most 7e-8 + 1.5e-9 |a| (1e-7 for |a| <= 20) where x^a is a normal float: the
 * rounding (2^-24), 2^f's 6.5e-9 and ln 2 times y's error, |a| (1.2e-9 + 2^-30) + 2^-31. The
 * coefficients come from scripts/fast_pow_coefficients.cpp (Remez fits rounded to the formats
 * below). x = 0, +inf, NaN and a = 0, +-inf, NaN give what powf gives; a negative x gives NaN
 * (powf gives a real result for an integer a). The products take only the high 32 bits of
 * 32 x 32, as three 16 x 16 -> 32 bit multiplies (the low one dropped: 0 to 2 units below). */
#include <string.h> /* memcpy: a float's bits */

/* log2(1 + u) = u P(u), P(u) = P0 - u (P1 - u (P2 - u (P3 - u (P4 - u P5)))): P0 in Q31, the
 * others in Q32 (units of 2^-31, 2^-32). */
#define DECO_FP_P0 0xb8aa3988u /* 1.44269484665 */
#define DECO_FP_P1 0xb8a935d0u /* 0.721331942846 */
#define DECO_FP_P2 0x7b00b7b1u /* 0.480479698924 */
#define DECO_FP_P3 0x5afd6601u /* 0.355429053427 */
#define DECO_FP_P4 0x411b1933u /* 0.254319739298 */
#define DECO_FP_P5 0x1f47a3b9u /* 0.122186882663 */
/* 2^f = 1 + f Q(f), Q(f) = Q0 + f (Q1 + f (Q2 + f (Q3 + f (Q4 + f Q5)))): Q0 in Q31, the others
 * in Q32. */
#define DECO_FP_Q0 0x58b90ad8u /* 0.693147044443 */
#define DECO_FP_Q1 0x3d7faaf3u /* 0.240229305552 */
#define DECO_FP_Q2 0x0e34488au /* 0.0554852806187 */
#define DECO_FP_Q3 0x027a1724u /* 0.0096754515669 */
#define DECO_FP_Q4 0x0051b593u /* 0.00124678464464 */
#define DECO_FP_Q5 0x000e2a0cu /* 0.000216129149533 */
/* -log2 r for r = 13/16, 11/16, 5/8, Q32. */
#define DECO_FP_LOG2_R1 0x4caffb8eu /* 0.299560281859 */
#define DECO_FP_LOG2_R2 0x8a62b07fu /* 0.540568381363 */
#define DECO_FP_LOG2_R3 0xad961ed1u /* 0.678071905113 */

/* GCC: deco_fast_powf is unused when the build maps DECO_POWF to a function of its own, and the
 * product below is worth inlining at each of its 13 uses (on the AVR its 16 x 16 bit multiplies
 * then clobber few registers instead of all a call may). */
#ifdef __GNUC__
#define DECO_FP_MAYBE_UNUSED __attribute__((unused))
#define DECO_FP_INLINE __attribute__((always_inline)) static inline
#else
#define DECO_FP_MAYBE_UNUSED
#define DECO_FP_INLINE static inline
#endif

/* The high 32 bits of a b, less the low 16 x 16 bit partial product (0 to 2 below). */
DECO_FP_INLINE uint32_t deco_fp_mulhi(uint32_t a, uint32_t b) {
#ifdef __AVR__
  /* The same sum; avr-gcc multiplies 16-bit halves read from memory with its 16 x 16 -> 32 bit
   * routine, but halves made by shifts with its 32 x 32 one (three times slower). */
  uint16_t x[2], y[2];
  memcpy(x, &a, sizeof x);
  memcpy(y, &b, sizeof y);
  return (uint32_t)x[1] * y[1] + (((uint32_t)x[1] * y[0]) >> 16) + (((uint32_t)x[0] * y[1]) >> 16);
#else
  const uint32_t a1 = a >> 16, a0 = a & 0xffffu, b1 = b >> 16, b0 = b & 0xffffu;
  return a1 * b1 + ((a1 * b0) >> 16) + ((a0 * b1) >> 16);
#endif
}

/* v >> k and v << k for k >= 0, 0 for k >= 32, in steps of 16, 8 and single bits (an 8-bit
 * target shifts a 32-bit word one bit at a time). */
static uint32_t deco_fp_shr(uint32_t v, int16_t k) {
  if (k >= 32) return 0;
  if (k & 16) v >>= 16;
  if (k & 8) v >>= 8;
  return v >> (k & 7);
}
static uint32_t deco_fp_shl(uint32_t v, int16_t k) {
  if (k >= 32) return 0;
  if (k & 16) v <<= 16;
  if (k & 8) v <<= 8;
  return v << (k & 7);
}

/* v 2^-k as an integer part (v >> k) and a Q32 fraction, for k >= 0. */
static uint32_t deco_fp_frac(uint32_t v, int16_t k) {
  return k <= 32 ? deco_fp_shl(v, (int16_t)(32 - k)) : deco_fp_shr(v, (int16_t)(k - 32));
}

/* The biased exponent field of a float's bits (shifts by 16 are byte moves on an 8-bit target,
 * a shift by 23 is 23 single ones). */
static uint8_t deco_fp_exponent(uint32_t bits) { return (uint8_t)((uint16_t)(bits >> 16) >> 7); }

/* x^a where x or a is 0, infinite or NaN, or x < 0. */
static float deco_fp_special(float x, float a) {
  if (isnan(a)) return x == 1.0f ? 1.0f : a;
  if (isnan(x)) return a == 0.0f ? 1.0f : x;
  if (x < 0.0f) return NAN;
  if (x == 0.0f) return a > 0.0f ? 0.0f : (a < 0.0f ? INFINITY : 1.0f);
  if (isinf(x)) return a > 0.0f ? INFINITY : (a < 0.0f ? 0.0f : 1.0f);
  if (x == 1.0f) return 1.0f; /* a = +-inf from here */
  return (x > 1.0f) == (a > 0.0f) ? INFINITY : 0.0f;
}

static DECO_FP_MAYBE_UNUSED float deco_fast_powf(float x, float a) {
  uint32_t bx, ba, m, am, u, s, l, p1, p2, i1, f1, i2, f2, zf, bits;
  int16_t e, ea, up = 0, n;
  int32_t zi;
  float r;
  memcpy(&bx, &x, sizeof bx);
  memcpy(&ba, &a, sizeof ba);
  /* x = +-0, negative, infinite or NaN; a infinite or NaN. */
  if (bx - 1u >= 0x7f7fffffu || (ba & 0x7f800000u) == 0x7f800000u) {
    return deco_fp_special(x, a);
  }
  ea = deco_fp_exponent(ba);
  if (ea == 0) return 1.0f; /* a = 0 or subnormal: |a log2 x| < 2^-118 */
  ea = (int16_t)(ea - 127); /* |a| = am 2^(ea - 23), am in [2^23, 2^24) */
  am = (ba & 0x7fffffu) | 0x800000u;
  if (ea > 14) { /* |a| >= 2^15: y computed for a 2^-up, then doubled up times */
    up = (int16_t)(ea - 14);
    ea = 14;
  }

  /* x = m 2^(e - 23), m in [2^23, 2^24). */
  e = deco_fp_exponent(bx);
  m = bx & 0x7fffffu;
  if (e == 0) { /* subnormal */
    e = 1;
    while (m < 0x8000u) {
      m <<= 8;
      e = (int16_t)(e - 8);
    }
    while (m < 0x800000u) {
      m <<= 1;
      e = (int16_t)(e - 1);
    }
  } else {
    m |= 0x800000u;
  }
  e = (int16_t)(e - 127);

  /* log2(m 2^-23) = log2(1 + u) - log2 r, u = m r 2^-23 - 1 in [0, 1/4) as Q32 (exact). */
  {
    const uint8_t j = (uint8_t)((uint8_t)(m >> 16) >> 5) & 3u;
    /* u = m 32 r 2^-5 - 2^32 = (m r 2^-23 - 1) 2^32: the product wraps past 2^32 exactly once. */
    const uint16_t r32 = j == 0 ? 512u : (j == 1 ? 416u : (j == 2 ? 352u : 320u));
    u = m * r32;
    s = DECO_FP_P5;
    s = DECO_FP_P4 - deco_fp_mulhi(u, s);
    s = DECO_FP_P3 - deco_fp_mulhi(u, s);
    s = DECO_FP_P2 - deco_fp_mulhi(u, s);
    s = DECO_FP_P1 - deco_fp_mulhi(u, s);
    s = DECO_FP_P0 - (deco_fp_mulhi(u, s) >> 1); /* P(u), Q31 */
    l = (deco_fp_mulhi(u << 2, s) + 1u) >> 1;    /* u P(u), Q32 */
    l += j == 0 ? 0u : (j == 1 ? DECO_FP_LOG2_R1 : (j == 2 ? DECO_FP_LOG2_R2 : DECO_FP_LOG2_R3));
  }

  /* z = |a| (e + l 2^-32) = zi + zf 2^-32 (zf in [0, 2^32)): |a| |e| = p1 2^(ea - 23) exactly,
   * |a| l 2^-32 = p2 2^(ea - 31) to 2 units of 2^(ea - 31). */
  p1 = am * (uint8_t)(e < 0 ? -e : e); /* |e| <= 149 */
  p2 = deco_fp_mulhi(am << 8, l);
  i1 = deco_fp_shr(p1, (int16_t)(23 - ea));
  f1 = deco_fp_frac(p1, (int16_t)(23 - ea));
  i2 = deco_fp_shr(p2, (int16_t)(31 - ea));
  f2 = deco_fp_frac(p2, (int16_t)(31 - ea));
  if (e >= 0) {
    zf = f1 + f2;
    zi = (int32_t)(i1 + i2 + (zf < f2 ? 1u : 0u));
  } else {
    zf = f2 - f1;
    zi = (int32_t)i2 - (int32_t)i1 - (f2 < f1 ? 1 : 0);
  }
  if (ba >> 31) { /* y = -z */
    zi = zf ? -zi - 1 : -zi;
    zf = 0u - zf;
  }
  for (; up > 0 && zi >= -256 && zi < 256; --up) { /* y = z 2^up */
    zi = 2 * zi + (int32_t)(zf >> 31);
    zf <<= 1;
  }
  if (zi >= 128) return INFINITY; /* 2^y >= 2^128 */
  if (zi < -151) return 0.0f;     /* 2^y < 2^-151: below half the smallest subnormal */
  n = (int16_t)zi;

  /* 2^(zf 2^-32) = 1 + s 2^-31. */
  s = DECO_FP_Q5;
  s = DECO_FP_Q4 + deco_fp_mulhi(zf, s);
  s = DECO_FP_Q3 + deco_fp_mulhi(zf, s);
  s = DECO_FP_Q2 + deco_fp_mulhi(zf, s);
  s = DECO_FP_Q1 + deco_fp_mulhi(zf, s);
  s = DECO_FP_Q0 + (deco_fp_mulhi(zf, s) >> 1); /* Q(f), Q31 */
  s = deco_fp_mulhi(zf, s);                     /* f Q(f), Q31 */
  if (s > 0x7fffffffu) s = 0x7fffffffu;         /* 2^f < 2 */

  n = (int16_t)(n + 127); /* the biased exponent */
  if (n >= 1) {
    /* The fraction rounded to 23 bits; a carry out of it raises the exponent (to +inf at 255). */
    bits = ((uint32_t)(uint16_t)(n << 7) << 16) + ((s + 0x80u) >> 8);
  } else {
    /* Subnormal: (2^31 + s) 2^(n - 158) is (2^31 + s) 2^(n - 9) units of 2^-149, rounded. */
    bits = (deco_fp_shr(0x80000000u + s, (int16_t)(8 - n)) + 1u) >> 1;
  }
  memcpy(&r, &bits, sizeof r);
  return r;
}
#endif /* DECO_FAST_POW */

/* m with the sign of s, for m >= 0 (the sign of a zero s does not matter here). */
static float deco_with_sign(float m, float s) { return s < 0.0f ? -m : m; }

/* |x|^a for x >= 0 with 0^a = 0 for every a >= 0, and x^0 = 1: never NaN from powf(0, a). */
static float deco_abs_pow(float abs_x, float a) {
  if (abs_x == 0.0f) return 0.0f;
  if (a == 0.0f) return 1.0f;
  return DECO_POWF(abs_x, a);
}

/* sig(x, a) = |x|^a sign(x); 0 at x = 0 for every a. */
static float deco_sig(float x, float a) {
  if (x == 0.0f) return 0.0f;
  if (a == 0.0f) return x > 0.0f ? 1.0f : -1.0f;
  return deco_with_sign(DECO_POWF(fabsf(x), a), x);
}

/* d/de of c sig(e, a) given |e|^a: c a |e|^(a-1), +inf at e = 0 for a < 1. */
static float deco_sig_slope(float c, float a, float abs_e, float abs_e_pow_a) {
  if (abs_e == 0.0f) return a < 1.0f ? INFINITY : c;
  return c * a * abs_e_pow_a / abs_e;
}

static float deco_min3(float a, float b, float c) {
  float m = a < b ? a : b;
  return m < c ? m : c;
}
static float deco_max3(float a, float b, float c) {
  float m = a > b ? a : b;
  return m > c ? m : c;
}

static int deco_finite2(float a, float b) { return isfinite(a) && isfinite(b); }

/* ------------------------------------------------------------------------------------------ */
/* The scalar equations of the semi-implicit steps (docs/theory.md 4.2 and 4.2.1): each is G(t) = 0
 * for an increasing G with G' >= 1 everywhere, solved by deco_solve() in a number of
 * evaluations that has a proved bound. */

/* One evaluation of G. */
typedef struct {
  float t;     /* the point */
  float g;     /* G(t) */
  float slope; /* G'(t) >= 1; +inf at a kink */
  float noise; /* the sum of the magnitudes of G's terms, which G(t) is rounded to */
  float aux;   /* corrector: z(t); observer: t^alpha_o */
  float daux;  /* d aux / dt */
} deco_point_t;

/* Backward Euler of the corrector. In z = xh2+ - y2 the equation is
 *   F(z) = z + b + P(z) + Q(z) = 0,  b = y2 - xh2,  P(z) = dt c1 sig(e1(z), rho),
 *   Q(z) = dt c2 sig(z, alpha_c),   e1(z) = xh1 - y1 + dt (y2 + z).
 * Inside |z| < z* = (alpha_c dt c2)^(1/(1 - alpha_c)), where Q' > 1, the fractional term
 * dominates and Newton in z diverges, so the unknown there is t = Q(z), in which that term is
 * linear; outside it is z shifted to meet it, t = z + sign(z) (z* / alpha_c - z*). t, dt/dz and
 * the slope of G(t) = F(z(t)) are continuous at |z| = z*, and G' >= 1 everywhere:
 *   |t| <  t* = z* / alpha_c:  z(t) = z* sig(t / t*, 1/alpha_c),  G(t) = z(t) + b + P(z(t)) + t,
 *   |t| >= t*:                 z(t) = t - sign(t) (t* - z*),      G(t) = F(z(t)). */
typedef struct {
  float dt;
  float e1_at_y2; /* e1(0) */
  float b;        /* y2 - xh2 */
  float tc1;      /* dt c1 */
  float tc2;      /* dt c2 */
  float z_star;   /* 0 where there is no inner region (alpha_c = 0 or 1) */
  float t_star;   /* z* / alpha_c */
  float rho, alpha, inv_alpha;
} deco_corrector_eq_t;

/* G at t, given z = z(t), Q(z(t)) = q_z and the slopes dz/dt and dQ/dt there. One powf. */
static void deco_corrector_at(const deco_corrector_eq_t* q, float t, float z, float q_z,
                              float dz_dt, float dq_dt, deco_point_t* e) {
  const float e1 = q->e1_at_y2 + q->dt * z;
  const float a1 = fabsf(e1);
  const float pow_rho = deco_abs_pow(a1, q->rho);
  const float p1 = q->tc1 * pow_rho; /* |P| */
  const float dp_dz = q->dt * deco_sig_slope(q->tc1, q->rho, a1, pow_rho);
  e->t = t;
  e->aux = z;
  e->daux = dz_dt;
  e->g = z + q->b + deco_with_sign(p1, e1) + q_z;
  e->slope = dz_dt * (1.0f + dp_dz) + dq_dt;
  if (isnan(e->slope)) e->slope = INFINITY; /* 0 inf where both kinks meet */
  e->noise = fabsf(z) + fabsf(q->b) + p1 + fabsf(q_z);
}

/* The outer region's G at z, t = z + sign(z) (t* - z*), given |z|^alpha_c. */
static void deco_corrector_outer(const deco_corrector_eq_t* q, float t, float z, float pow_a,
                                 deco_point_t* e) {
  deco_corrector_at(q, t, z, q->tc2 * deco_with_sign(pow_a, z), 1.0f,
                    deco_sig_slope(q->tc2, q->alpha, fabsf(z), pow_a), e);
}

/* G at t. Two powf. */
static void deco_corrector_at_t(const deco_corrector_eq_t* q, float t, deco_point_t* e) {
  const float at = fabsf(t);
  if (at < q->t_star) {
    const float az = q->z_star * deco_abs_pow(at / q->t_star, q->inv_alpha);
    deco_corrector_at(q, t, deco_with_sign(az, t), t, at == 0.0f ? 0.0f : q->inv_alpha * az / at,
                      1.0f, e);
  } else {
    const float z = t - deco_with_sign(q->t_star - q->z_star, t);
    deco_corrector_outer(q, t, z, deco_abs_pow(fabsf(z), q->alpha), e);
  }
}

/* G at the t of a given z. Two powf. */
static void deco_corrector_at_z(const deco_corrector_eq_t* q, float z, deco_point_t* e) {
  const float az = fabsf(z);
  const float pow_a = deco_abs_pow(az, q->alpha);
  if (az < q->z_star) {
    /* t = Q(z), dz/dt = 1 / Q'(z) = |z| / (alpha_c |Q(z)|) */
    const float q_z = q->tc2 * deco_with_sign(pow_a, z);
    const float aq = fabsf(q_z);
    deco_corrector_at(q, q_z, z, q_z, aq == 0.0f ? 0.0f : q->inv_alpha * az / aq, 1.0f, e);
  } else {
    deco_corrector_outer(q, z + deco_with_sign(q->t_star - q->z_star, z), z, pow_a, e);
  }
}

/* Backward Euler of the observer in u = |e|, e = xh3+ - y2:
 *   G(u) = u + A u^alpha_o + B u^p - |r| = 0 on [0, |r|]. One powf and one sqrtf. */
typedef struct {
  float a, p, big_a, big_b, abs_r;
} deco_observer_eq_t;

static void deco_observer_at(const deco_observer_eq_t* q, float u, deco_point_t* e) {
  const float pow_a = deco_abs_pow(u, q->a);
  const float pow_p = sqrtf(u * pow_a);
  const float sum = u + q->big_a * pow_a + q->big_b * pow_p;
  e->t = u;
  e->aux = pow_a;
  e->g = sum - q->abs_r;
  e->daux = deco_sig_slope(1.0f, q->a, u, pow_a);
  e->slope = 1.0f + q->big_a * e->daux + deco_sig_slope(q->big_b, q->p, u, pow_p);
  e->noise = sum + q->abs_r;
}

/* Which equation deco_solve() works on. */
enum { DECO_EQ_CORRECTOR, DECO_EQ_OBSERVER };

static void deco_eval(int which, const void* eq, float t, deco_point_t* e) {
  if (which == DECO_EQ_CORRECTOR)
    deco_corrector_at_t((const deco_corrector_eq_t*)eq, t, e);
  else
    deco_observer_at((const deco_observer_eq_t*)eq, t, e);
}

/* z(t) of the corrector, t^alpha_o of the observer, at a point not evaluated. At most one powf. */
static float deco_aux(int which, const void* eq, float t) {
  if (which == DECO_EQ_CORRECTOR) {
    const deco_corrector_eq_t* q = (const deco_corrector_eq_t*)eq;
    const float at = fabsf(t);
    if (!(at < q->t_star)) return t - deco_with_sign(q->t_star - q->z_star, t);
    return deco_with_sign(q->z_star * deco_abs_pow(at / q->t_star, q->inv_alpha), t);
  }
  return deco_abs_pow(t, ((const deco_observer_eq_t*)eq)->a);
}

/* G' >= 1: the root lies within |G(t)| of t, on the side G's sign says. */
static void deco_narrow(float* lo, float* hi, const deco_point_t* e) {
  if (e->g > 0.0f) {
    const float b = e->t - e->g;
    if (e->t < *hi) *hi = e->t;
    if (b > *lo) *lo = b;
  } else if (e->g < 0.0f) {
    const float b = e->t - e->g;
    if (e->t > *lo) *lo = e->t;
    if (b < *hi) *hi = b;
  }
  if (*lo > *hi) *lo = *hi = e->t; /* rounding in t - G(t) */
}

/* Newton's step from *e; at a kink (slope +inf) the step of slope 1, to the end of the bracket
 * that G' >= 1 gives, which is the root where the other terms are flat. */
static float deco_newton(const deco_point_t* e) {
  return e->t - (e->slope < INFINITY ? e->g / e->slope : e->g);
}

/* True when G(t)'s residual is at float precision, so that the root is within |G| of t; then
 * one more Newton step, with aux to first order, takes out the residual's bias (no evaluation). */
static int deco_converged(deco_point_t* e) {
  if (fabsf(e->g) > FLT_EPSILON * e->noise) return 0;
  if (e->slope < INFINITY && e->daux < INFINITY) {
    const float step = e->g / e->slope;
    e->t -= step;
    e->aux -= e->daux * step;
  }
  return 1;
}

/* The most halvings deco_solve() plans: a bracket of width <= 2 max(|lo|, |hi|) reaches the
 * stop width 8 FLT_EPSILON max(|lo|, |hi|) in 21 (docs/theory.md 4.2.1). */
#define DECO_HALVINGS_MAX 21

/* The root of G (increasing, G' >= 1) in [lo, hi], given the evaluation *e at a point of
 * [lo, hi]; on return *e holds the root's t and aux. Newton's method from the last point, each
 * step held to the interval around the bracket's midpoint that still lets the bracket reach
 * the stop width within the planned halvings plus one (the bound of the ITP method): at most
 * DECO_HALVINGS_MAX + 2 evaluations of G including the first, and one aux, whatever G does.
 * Stops early when the residual is at float precision (deco_converged). */
static void deco_solve(int which, const void* eq, float lo, float hi, deco_point_t* e) {
  float scale, stop, radius;
  int n, k;
  if (deco_converged(e)) return;
  deco_narrow(&lo, &hi, e);
  scale = deco_max3(fabsf(lo), fabsf(hi), 0.0f);
  stop = 8.0f * FLT_EPSILON * scale; /* the width at which the bracket is the answer */
  radius = stop;
  for (n = 0; n < DECO_HALVINGS_MAX && radius < hi - lo; ++n) radius *= 2.0f;
  /* radius = (stop / 2) 2^(n + 1): after step k the width is at most radius / 2^k. */
  for (k = 0; k <= n; ++k) {
    const float w = hi - lo;
    const float mid = lo + 0.5f * w;
    float x, r;
    if (!(w > stop) || !(w > 4.0f * FLT_EPSILON * deco_max3(fabsf(lo), fabsf(hi), 0.0f))) break;
    x = deco_newton(e);
    /* A step below half an ulp: try the neighbour on the root's side. */
    if (x == e->t)
      x = e->t - deco_with_sign(deco_max3(fabsf(e->t) * FLT_EPSILON, FLT_MIN, 0.0f), e->g);
    if (!(x >= lo && x <= hi)) x = mid;
    r = radius - 0.5f * w - FLT_EPSILON * scale;
    if (r < 0.0f) r = 0.0f;
    if (x > mid + r) x = mid + r;
    if (x < mid - r) x = mid - r;
    radius *= 0.5f;
    deco_eval(which, eq, x, e);
    if (deco_converged(e)) return;
    deco_narrow(&lo, &hi, e);
  }
  /* The bracket is at the stop width: the answer is Newton's step from the last point where it
   * stays in the bracket (far closer to the root than the bracket's width), else the midpoint. */
  e->t = deco_newton(e);
  if (!(e->t >= lo && e->t <= hi)) e->t = lo + 0.5f * (hi - lo);
  e->aux = deco_aux(which, eq, e->t);
}

/* ------------------------------------------------------------------------------------------ */
/* Signal corrector, eq. (13) */

void deco_corrector_init(deco_corrector_params_t* p, float k1, float k2, float alpha_c, float eps_c,
                         float ts, uint8_t scheme) {
  p->k1 = k1;
  p->k2 = k2;
  p->alpha_c = alpha_c;
  p->eps_c = eps_c;
  p->rho = alpha_c / (2.0f - alpha_c);
  p->c1 = k1 * DECO_POWF(eps_c, p->rho - 3.0f);
  p->c2 = k2 / (eps_c * eps_c * eps_c);
  p->inv_alpha = alpha_c > 0.0f ? 1.0f / alpha_c : 0.0f;
  p->z_exp = alpha_c < 1.0f ? 1.0f / (1.0f - alpha_c) : 0.0f;
  p->ts = ts;
  p->z_star = (alpha_c > 0.0f && alpha_c < 1.0f) ? DECO_POWF(alpha_c * ts * p->c2, p->z_exp) : 0.0f;
  p->scheme = scheme;
}

/* (xh1', xh2') at (x1, x2). Two powf. */
static void deco_corrector_rhs(const deco_corrector_params_t* p, float x1, float x2, float y1,
                               float y2, float* d1, float* d2) {
  *d1 = x2;
  *d2 = -p->c1 * deco_sig(x1 - y1, p->rho) - p->c2 * deco_sig(x2 - y2, p->alpha_c);
}

static void deco_corrector_semi_implicit(const deco_corrector_params_t* p, float x1, float x2,
                                         float y1, float y2, float dt, float* n1, float* n2) {
  deco_corrector_eq_t q;
  deco_point_t e;
  float z_kink, t_kink, lo, hi, v;
  q.dt = dt;
  q.e1_at_y2 = x1 - y1 + dt * y2;
  q.b = y2 - x2;
  q.tc1 = dt * p->c1;
  q.tc2 = dt * p->c2;
  q.rho = p->rho;
  q.alpha = p->alpha_c;
  q.inv_alpha = p->inv_alpha;
  if (dt == p->ts)
    q.z_star = p->z_star;
  else
    q.z_star =
        (p->alpha_c > 0.0f && p->alpha_c < 1.0f) ? DECO_POWF(p->alpha_c * q.tc2, p->z_exp) : 0.0f;
  q.t_star = q.z_star * p->inv_alpha;
  /* Start from xh2+ = xh2 (z = xh2 - y2), the last root. The root lies between it, z = 0 and
   * the z where e1 = 0, where every term of F changes sign; in t, a point inside (-z*, z*) is
   * replaced by the end of that interval on its side, which holds its t. */
  deco_corrector_at_z(&q, x2 - y2, &e);
  z_kink = -q.e1_at_y2 / dt;
  t_kink = fabsf(z_kink) < q.z_star ? deco_with_sign(q.t_star, z_kink)
                                    : z_kink + deco_with_sign(q.t_star - q.z_star, z_kink);
  lo = deco_min3(e.t, 0.0f, t_kink);
  hi = deco_max3(e.t, 0.0f, t_kink);
  deco_solve(DECO_EQ_CORRECTOR, &q, lo, hi, &e);
  v = y2 + e.aux;
  *n1 = x1 + dt * v;
  *n2 = v;
}

void deco_corrector_step(const deco_corrector_params_t* p, deco_corrector_state_t* s, float y1,
                         float y2, float dt) {
  float n1, n2;
  if (!(deco_finite2(y1, y2) && isfinite(dt) && dt > 0.0f)) {
    s->flags |= DECO_FLAG_BAD_INPUT;
    return;
  }
  switch (p->scheme) {
    case DECO_RK4: {
      const float h = 0.5f * dt;
      float a1, a2, b1, b2, c1, c2, d1, d2;
      deco_corrector_rhs(p, s->x1, s->x2, y1, y2, &a1, &a2);
      deco_corrector_rhs(p, s->x1 + h * a1, s->x2 + h * a2, y1, y2, &b1, &b2);
      deco_corrector_rhs(p, s->x1 + h * b1, s->x2 + h * b2, y1, y2, &c1, &c2);
      deco_corrector_rhs(p, s->x1 + dt * c1, s->x2 + dt * c2, y1, y2, &d1, &d2);
      n1 = s->x1 + dt / 6.0f * (a1 + 2.0f * b1 + 2.0f * c1 + d1);
      n2 = s->x2 + dt / 6.0f * (a2 + 2.0f * b2 + 2.0f * c2 + d2);
      break;
    }
    case DECO_SEMI_IMPLICIT:
      deco_corrector_semi_implicit(p, s->x1, s->x2, y1, y2, dt, &n1, &n2);
      break;
    default: { /* DECO_FORWARD_EULER */
      float d1, d2;
      deco_corrector_rhs(p, s->x1, s->x2, y1, y2, &d1, &d2);
      n1 = s->x1 + dt * d1;
      n2 = s->x2 + dt * d2;
      break;
    }
  }
  if (!deco_finite2(n1, n2)) {
    s->flags |= DECO_FLAG_OVERFLOW;
    return;
  }
  s->x1 = n1;
  s->x2 = n2;
}

/* ------------------------------------------------------------------------------------------ */
/* Uncertainty observer, eq. (14) */

void deco_observer_init(deco_observer_params_t* p, float k3, float k4, float alpha_o, float eps_o,
                        uint8_t scheme) {
  p->k3 = k3;
  p->k4 = k4;
  p->alpha_o = alpha_o;
  p->eps_o = eps_o;
  p->d3 = k3 / (eps_o * eps_o);
  p->d4 = k4 / eps_o;
  p->p = 0.5f * (alpha_o + 1.0f);
  p->scheme = scheme;
}

/* (xh3', xh4') at (x3, x4). One powf and one sqrtf. */
static void deco_observer_rhs(const deco_observer_params_t* p, float x3, float x4, float y2,
                              float h, float* d3, float* d4) {
  const float e = x3 - y2;
  const float abs_e = fabsf(e);
  const float pa = deco_abs_pow(abs_e, p->alpha_o); /* |e|^alpha_o */
  const float pp = sqrtf(abs_e * pa);               /* |e|^((alpha_o + 1)/2) */
  *d3 = x4 - p->d4 * deco_with_sign(pp, e) + h;
  *d4 = -p->d3 * deco_with_sign(pa, e);
}

void deco_observer_step(const deco_observer_params_t* p, deco_observer_state_t* s, float y2,
                        float h, float dt) {
  float n3, n4;
  if (!(deco_finite2(y2, h) && isfinite(dt) && dt > 0.0f)) {
    s->flags |= DECO_FLAG_BAD_INPUT;
    return;
  }
  switch (p->scheme) {
    case DECO_RK4: {
      const float hh = 0.5f * dt;
      float a3, a4, b3, b4, c3, c4, d3, d4;
      deco_observer_rhs(p, s->x3, s->x4, y2, h, &a3, &a4);
      deco_observer_rhs(p, s->x3 + hh * a3, s->x4 + hh * a4, y2, h, &b3, &b4);
      deco_observer_rhs(p, s->x3 + hh * b3, s->x4 + hh * b4, y2, h, &c3, &c4);
      deco_observer_rhs(p, s->x3 + dt * c3, s->x4 + dt * c4, y2, h, &d3, &d4);
      n3 = s->x3 + dt / 6.0f * (a3 + 2.0f * b3 + 2.0f * c3 + d3);
      n4 = s->x4 + dt / 6.0f * (a4 + 2.0f * b4 + 2.0f * c4 + d4);
      break;
    }
    case DECO_SEMI_IMPLICIT: {
      /* e + A sig(e, alpha_o) + B sig(e, p) = r, A = dt^2 d3, B = dt d4,
       * r = xh3 + dt (xh4 + h) - y2: e has the sign of r and |e| <= |r|. */
      deco_observer_eq_t q;
      deco_point_t pt;
      const float r = s->x3 + dt * (s->x4 + h) - y2;
      float u, pow_p, dt_d3_pow_a;
      q.a = p->alpha_o;
      q.p = p->p;
      q.big_a = dt * dt * p->d3;
      q.big_b = dt * p->d4;
      q.abs_r = fabsf(r);
      if (!isfinite(r)) {
        s->flags |= DECO_FLAG_OVERFLOW;
        return;
      }
      deco_observer_at(&q, q.abs_r, &pt);
      deco_solve(DECO_EQ_OBSERVER, &q, 0.0f, q.abs_r, &pt);
      u = pt.t;
      /* xh4 from the equation the root satisfies, A |e|^alpha_o = |r| - |e| - B |e|^p, not
       * from |e|^alpha_o of the rounded root, which the power alpha_o < 1 would amplify. */
      pow_p = sqrtf(u * pt.aux);
      dt_d3_pow_a = q.abs_r - u - q.big_b * pow_p;
      if (dt_d3_pow_a < 0.0f) dt_d3_pow_a = 0.0f;
      dt_d3_pow_a /= dt;
      n3 = y2 + deco_with_sign(u, r);
      n4 = s->x4 - deco_with_sign(dt_d3_pow_a, r);
      break;
    }
    default: { /* DECO_FORWARD_EULER */
      float d3, d4;
      deco_observer_rhs(p, s->x3, s->x4, y2, h, &d3, &d4);
      n3 = s->x3 + dt * d3;
      n4 = s->x4 + dt * d4;
      break;
    }
  }
  if (!deco_finite2(n3, n4)) {
    s->flags |= DECO_FLAG_OVERFLOW;
    return;
  }
  s->x3 = n3;
  s->x4 = n4;
}
