/* decotune_estimators.c: see decotune_estimators.h. The same algorithms as decotune's engine
 * (engine/src/estimators.cpp, docs/theory.md section 4), in float. */
#include "decotune_estimators.h"

#include <float.h>
#include <math.h>

/* The power function; a build may substitute its own (the host tests count the calls). */
#ifndef DECO_POWF
#define DECO_POWF powf
#endif

/* Newton iterations of one scalar solve at most (bisection alone needs about 30 in float). */
#define DECO_MAX_ITERATIONS 200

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
/* The scalar equations of the semi-implicit steps. */

/* Backward Euler of the corrector, in z = xh2+ - y2 (docs/theory.md 4.2):
 *   F(z) = z + (y2 - xh2) + dt c1 sig(e1(z), rho) + dt c2 sig(z, alpha_c),
 *   e1(z) = xh1 - y1 + dt (y2 + z). */
typedef struct {
  const deco_corrector_params_t* p;
  float dt;
  float e1_at_y2; /* e1(0) */
  float y2_minus_x2;
} deco_corrector_eq_t;

/* dt c1 sig(e1(z), rho) and its derivative in z. */
static float deco_position_term(const deco_corrector_eq_t* q, float z, float* slope) {
  const float e1 = q->e1_at_y2 + q->dt * z;
  const float a1 = fabsf(e1);
  const float p1 = deco_abs_pow(a1, q->p->rho);
  *slope = q->dt * q->dt * deco_sig_slope(q->p->c1, q->p->rho, a1, p1);
  return q->dt * q->p->c1 * deco_with_sign(p1, e1);
}

/* F(z) given |z|^alpha_c = abs_z_pow_a. */
static float deco_corrector_f(const deco_corrector_eq_t* q, float z, float abs_z_pow_a,
                              float* slope) {
  float dp;
  const float pt = deco_position_term(q, z, &dp);
  *slope = 1.0f + dp + q->dt * deco_sig_slope(q->p->c2, q->p->alpha_c, fabsf(z), abs_z_pow_a);
  return z + q->y2_minus_x2 + pt + q->dt * q->p->c2 * deco_with_sign(abs_z_pow_a, z);
}

/* The equation in w = sig(z, alpha_c) (inside |z| < z*, where Newton in z diverges). */
static float deco_corrector_fw(const deco_corrector_eq_t* q, float x, float* slope) {
  const float ax = fabsf(x);
  const float az = deco_abs_pow(ax, q->p->inv_alpha); /* |z| */
  const float zz = deco_with_sign(az, x);
  float dp;
  const float pt = deco_position_term(q, zz, &dp);
  const float dz_dw = ax == 0.0f ? 0.0f : q->p->inv_alpha * az / ax;
  const float tc2 = q->dt * q->p->c2;
  *slope = dz_dw == 0.0f ? tc2 : dz_dw * (1.0f + dp) + tc2;
  if (isnan(*slope)) *slope = INFINITY;
  return zz + q->y2_minus_x2 + pt + tc2 * x;
}

/* Backward Euler of the observer in u = |e|, e = xh3+ - y2:
 *   u + A u^alpha_o + B u^p = |r|. */
typedef struct {
  float a, p, big_a, big_b, abs_r;
} deco_observer_eq_t;

static float deco_observer_f(const deco_observer_eq_t* q, float x, float* slope) {
  const float pow_a = deco_abs_pow(x, q->a);
  const float pow_p = sqrtf(x * pow_a);
  *slope =
      1.0f + deco_sig_slope(q->big_a, q->a, x, pow_a) + deco_sig_slope(q->big_b, q->p, x, pow_p);
  return x + q->big_a * pow_a + q->big_b * pow_p - q->abs_r;
}

/* Which equation deco_solve() works on. */
enum { DECO_EQ_CORRECTOR_Z, DECO_EQ_CORRECTOR_W, DECO_EQ_OBSERVER };

static float deco_eval(int which, const void* eq, float x, float* slope) {
  switch (which) {
    case DECO_EQ_CORRECTOR_Z: {
      const deco_corrector_eq_t* q = (const deco_corrector_eq_t*)eq;
      return deco_corrector_f(q, x, deco_abs_pow(fabsf(x), q->p->alpha_c), slope);
    }
    case DECO_EQ_CORRECTOR_W:
      return deco_corrector_fw((const deco_corrector_eq_t*)eq, x, slope);
    default:
      return deco_observer_f((const deco_observer_eq_t*)eq, x, slope);
  }
}

/* Root of a non-decreasing f on [lo, hi] with f(lo) <= 0 <= f(hi): Newton's method
 * safeguarded with bisection, to the last bits of float (the engine's solve_monotone). */
static float deco_solve(int which, const void* eq, float lo, float hi, float x) {
  float scale, tol;
  int it;
  if (!(lo < hi)) return lo;
  if (x < lo) x = lo;
  if (x > hi) x = hi;
  scale = deco_max3(fabsf(lo), fabsf(hi), FLT_MIN);
  tol = 4.0f * FLT_EPSILON * scale;
  for (it = 0; it < DECO_MAX_ITERATIONS; ++it) {
    float slope = 0.0f, next;
    const float fx = deco_eval(which, eq, x, &slope);
    if (fx == 0.0f) return x;
    if (fx < 0.0f)
      lo = x;
    else
      hi = x;
    if (hi - lo <= tol) break;
    next = x - fx / slope;
    if (!(next > lo && next < hi) || next == x) next = 0.5f * (lo + hi);
    if (fabsf(next - x) <= tol) {
      x = next;
      break;
    }
    x = next;
  }
  return x;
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
  p->z_star = (alpha_c > 0.0f && alpha_c < 1.0f) ? DECO_POWF(ts * p->c2, p->z_exp) : 0.0f;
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
  const float alpha = p->alpha_c;
  deco_corrector_eq_t q;
  float z_kink, z_start, lo, hi, z, z_star, unused, v;
  q.p = p;
  q.dt = dt;
  q.e1_at_y2 = x1 - y1 + dt * y2;
  q.y2_minus_x2 = y2 - x2;
  z_kink = -q.e1_at_y2 / dt;
  z_start = x2 - y2;
  lo = deco_min3(z_start, 0.0f, z_kink);
  hi = deco_max3(z_start, 0.0f, z_kink);

  if (dt == p->ts)
    z_star = p->z_star;
  else
    z_star = (alpha > 0.0f && alpha < 1.0f) ? DECO_POWF(dt * p->c2, p->z_exp) : 0.0f;

  if (alpha == 0.0f || alpha >= 1.0f || !(z_star > 0.0f)) {
    z = deco_solve(DECO_EQ_CORRECTOR_Z, &q, lo, hi, z_start);
  } else {
    /* z*^alpha = z* / (dt c2), since z*^(1 - alpha) = dt c2: no powf. */
    const float z_star_pow_a = z_star / (dt * p->c2);
    if (hi > z_star && deco_corrector_f(&q, z_star, z_star_pow_a, &unused) < 0.0f) {
      z = deco_solve(DECO_EQ_CORRECTOR_Z, &q, z_star, hi, z_start);
    } else if (lo < -z_star && deco_corrector_f(&q, -z_star, z_star_pow_a, &unused) > 0.0f) {
      z = deco_solve(DECO_EQ_CORRECTOR_Z, &q, lo, -z_star, z_start);
    } else {
      float w;
      if (lo < -z_star) lo = -z_star;
      if (hi > z_star) hi = z_star;
      w = deco_solve(DECO_EQ_CORRECTOR_W, &q, deco_sig(lo, alpha), deco_sig(hi, alpha),
                     deco_sig(z_start, alpha));
      z = deco_sig(w, p->inv_alpha);
    }
  }
  v = y2 + z;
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
      u = deco_solve(DECO_EQ_OBSERVER, &q, 0.0f, q.abs_r, q.abs_r);
      /* xh4 from the equation the root satisfies, A |e|^alpha_o = |r| - |e| - B |e|^p, not
       * from |e|^alpha_o of the rounded root, which the power alpha_o < 1 would amplify. */
      pow_p = sqrtf(u * deco_abs_pow(u, q.a));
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
