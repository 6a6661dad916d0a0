/* solver_stress.c: drives the semi-implicit steps of firmware/decotune_estimators.c over
 * realistic and adversarial states, counts their powf calls, and measures each corrector root
 * against the exact root of the same float equation found in long double (test
 * tests/semi_implicit_bound_test.cpp, docs/theory.md section 4.2.1).
 *
 * Built with -DDECO_POWF=counted_powf. Usage:
 *   solver_stress random N    N random and adversarial states for each parameter set
 *   solver_stress trace FILE  the paper set stepped along the inputs "y1 y2 h" of FILE, once as
 *                             they are and once with a 10 m GPS jump every other step
 *   solver_stress track FILE  the latter's states, one line per step
 * Prints one line per family: "family <name> steps <n> corrector_max <powf> corrector_mean
 * <powf> observer_max <powf> observer_mean <powf> error_max <corrector root error, units of
 * FLT_EPSILON S> observer_error_max <observer root error, units of FLT_EPSILON |r|>". */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "decotune_params.h"

static unsigned long powf_calls;
float counted_powf(float x, float a);
float counted_powf(float x, float a) {
  ++powf_calls;
  return powf(x, a);
}

typedef struct {
  const char* name;
  unsigned long steps, corrector_max, observer_max;
  double corrector_sum, observer_sum, error_max, observer_error_max;
} family_t;

static long double sigl(long double x, long double a) {
  if (x == 0.0L) return 0.0L;
  if (a == 0.0L) return x > 0.0L ? 1.0L : -1.0L;
  return x < 0.0L ? -powl(-x, a) : powl(x, a);
}

/* The float equation of the step, F(z) = z + b + dt c1 sig(e1, rho) + dt c2 sig(z, alpha_c) with
 * b and e1(0) rounded to float as the step rounds them, solved by bisection in long double.
 * *scale receives a bound on S, the largest magnitude of the solver's bracket after its first
 * point (docs/theory.md 4.2.1): |z_start| + |F(z_start)| + t*. */
static long double exact_z(const deco_corrector_params_t* p, float x1, float x2, float y1, float y2,
                           float dt, long double* scale) {
  const long double e0 = (long double)(x1 - y1 + dt * y2);
  const long double b = (long double)(y2 - x2);
  const long double tc1 = (long double)(dt * p->c1), tc2 = (long double)(dt * p->c2);
  const long double z_start = (long double)(x2 - y2);
  const long double zk = -e0 / dt;
  long double lo = z_start < 0.0L ? z_start : 0.0L, hi = z_start > 0.0L ? z_start : 0.0L, f0;
  int i;
  if (zk < lo) lo = zk;
  if (zk > hi) hi = zk;
  f0 = tc1 * sigl(e0 + (long double)dt * z_start, p->rho) + tc2 * sigl(z_start, p->alpha_c);
  {
    /* t* = z* / alpha_c for this dt (0 without an inner region) */
    const long double a = p->alpha_c;
    const long double t_star = (a > 0.0L && a < 1.0L) ? powl(a * tc2, 1.0L / (1.0L - a)) / a : 0.0L;
    *scale = fabsl(z_start) + fabsl(f0) + t_star;
  }
  for (i = 0; i < 130; ++i) {
    const long double m = 0.5L * (lo + hi);
    long double f;
    if (m <= lo || m >= hi) break;
    f = m + b + tc1 * sigl(e0 + (long double)dt * m, p->rho) + tc2 * sigl(m, p->alpha_c);
    if (f < 0.0L)
      lo = m;
    else
      hi = m;
  }
  return 0.5L * (lo + hi);
}

static uint32_t rng_state = 12345u;
static double uniform(void) { /* [0, 1) */
  rng_state = rng_state * 1664525u + 1013904223u;
  return (double)(rng_state >> 8) * (1.0 / 16777216.0);
}
static float centred(double half_width) { return (float)((2.0 * uniform() - 1.0) * half_width); }

/* The observer's |e| = u solving u + A u^alpha_o + B u^p = |r|, in long double. */
static long double exact_u(const deco_observer_params_t* p, float x3, float x4, float y2, float h,
                           float dt, long double* abs_r) {
  const long double r = fabsl((long double)(x3 + dt * (x4 + h) - y2));
  const long double big_a = (long double)(dt * dt * p->d3), big_b = (long double)(dt * p->d4);
  long double lo = 0.0L, hi = r;
  int i;
  for (i = 0; i < 130; ++i) {
    const long double m = 0.5L * (lo + hi);
    if (m + big_a * sigl(m, p->alpha_o) + big_b * sigl(m, p->p) < r)
      lo = m;
    else
      hi = m;
  }
  *abs_r = r;
  return 0.5L * (lo + hi);
}

/* One step of each estimator from the given state; counts and checks it. */
static void step_once(family_t* f, const deco_corrector_params_t* cp,
                      const deco_observer_params_t* op, float x1, float x2, float y1, float y2,
                      float x3, float x4, float h, float dt, int check_root) {
  deco_corrector_state_t cs;
  deco_observer_state_t os;
  unsigned long c, o;
  cs.x1 = x1;
  cs.x2 = x2;
  cs.flags = 0;
  os.x3 = x3;
  os.x4 = x4;
  os.flags = 0;
  powf_calls = 0;
  deco_corrector_step(cp, &cs, y1, y2, dt);
  c = powf_calls;
  powf_calls = 0;
  deco_observer_step(op, &os, y2, h, dt);
  o = powf_calls;
  ++f->steps;
  f->corrector_sum += (double)c;
  f->observer_sum += (double)o;
  if (c > f->corrector_max) f->corrector_max = c;
  if (o > f->observer_max) f->observer_max = o;
  if (check_root && cs.flags == 0) {
    long double scale;
    const long double z = exact_z(cp, x1, x2, y1, y2, dt, &scale);
    /* the step returns xh2+ = y2 + z(t): compare z = xh2+ - y2 */
    const long double err = fabsl(((long double)cs.x2 - (long double)y2) - z);
    const long double ulp_y2 = (long double)FLT_EPSILON * fabsl((long double)y2);
    const double units =
        scale > 0.0L
            ? (double)((err - ulp_y2 > 0 ? err - ulp_y2 : 0) / ((long double)FLT_EPSILON * scale))
            : 0.0;
    if (units > f->error_max) f->error_max = units;
  }
  if (check_root && os.flags == 0) {
    long double abs_r;
    const long double u = exact_u(op, x3, x4, y2, h, dt, &abs_r);
    const long double err = fabsl(fabsl((long double)os.x3 - (long double)y2) - u);
    const long double ulp_y2 = (long double)FLT_EPSILON * fabsl((long double)y2);
    const double units =
        abs_r > 0.0L
            ? (double)((err - ulp_y2 > 0 ? err - ulp_y2 : 0) / ((long double)FLT_EPSILON * abs_r))
            : 0.0;
    if (units > f->observer_error_max) f->observer_error_max = units;
  }
}

static void print_family(const family_t* f) {
  printf(
      "family %s steps %lu corrector_max %lu corrector_mean %.3f observer_max %lu "
      "observer_mean %.3f error_max %.3f observer_error_max %.3f\n",
      f->name, f->steps, f->corrector_max, f->corrector_sum / (double)f->steps, f->observer_max,
      f->observer_sum / (double)f->steps, f->error_max, f->observer_error_max);
}

/* Random and adversarial states around the inputs: both estimates off by up to 20 m and
 * 10 m/s on scales from 1 to 1e-8, one kink (e1 = 0: xh1 + dt y2 = y1; z = 0: xh2 = y2), both
 * kinks at once, and jumps of up to 20 m and 10 m/s. */
static void random_family(const char* name, const deco_corrector_params_t* cp,
                          const deco_observer_params_t* op, long n, float dt) {
  family_t f = {0};
  long i;
  f.name = name;
  for (i = 0; i < n; ++i) {
    const int kind = (int)(uniform() * 6.0);
    const float y1 = centred(20.0), y2 = centred(10.0);
    float x1 = y1 + centred(20.0 * pow(10.0, -8.0 * uniform()));
    float x2 = y2 + centred(10.0 * pow(10.0, -8.0 * uniform()));
    const float x3 = y2 + centred(10.0 * pow(10.0, -8.0 * uniform()));
    const float x4 = centred(20.0), h = centred(20.0);
    switch (kind) {
      case 1: /* the position term's kink */
        x1 = y1 - dt * y2 + centred(1e-6);
        break;
      case 2: /* the velocity term's kink */
        x2 = y2 * (1.0f + centred(1e-6));
        break;
      case 3: /* both at once */
        x1 = y1 - dt * y2 + centred(1e-6);
        x2 = y2 + centred(1e-7);
        break;
      case 4: /* a GPS jump */
        x1 = y1 + centred(20.0);
        break;
      case 5: /* a velocity jump */
        x2 = y2 + centred(10.0);
        break;
      default:
        break;
    }
    step_once(&f, cp, op, x1, x2, y1, y2, x3, x4, h, dt, i % 64 == 0);
  }
  print_family(&f);
}

static void trace_family(const char* name, const deco_corrector_params_t* cp,
                         const deco_observer_params_t* op, const char* path, int jumps) {
  family_t f = {0};
  deco_corrector_state_t cs = DECO_CORRECTOR_STATE_INIT;
  deco_observer_state_t os = DECO_OBSERVER_STATE_INIT;
  float y1, y2, h;
  unsigned long i = 0;
  FILE* in = fopen(path, "r");
  if (!in) {
    fprintf(stderr, "cannot read %s\n", path);
    exit(2);
  }
  f.name = name;
  while (fscanf(in, "%f %f %f", &y1, &y2, &h) == 3) {
    if (jumps && (i & 1u)) y1 += 10.0f;
    step_once(&f, cp, op, cs.x1, cs.x2, y1, y2, os.x3, os.x4, h, DECO_SAMPLE_PERIOD_S, 1);
    deco_corrector_step(cp, &cs, y1, y2, DECO_SAMPLE_PERIOD_S);
    deco_observer_step(op, &os, y2, h, DECO_SAMPLE_PERIOD_S);
    ++i;
  }
  fclose(in);
  print_family(&f);
}

/* The paper set's channel x stepped along FILE with a 10 m GPS jump at every other step; prints
 * xh1 xh2 xh3 xh4 after each step (for the comparison with the double engine). */
static int track(const char* path) {
  const deco_corrector_params_t cp = DECO_X_CORRECTOR;
  const deco_observer_params_t op = DECO_X_OBSERVER;
  deco_corrector_state_t cs = DECO_CORRECTOR_STATE_INIT;
  deco_observer_state_t os = DECO_OBSERVER_STATE_INIT;
  float y1, y2, h;
  unsigned long i = 0;
  FILE* in = fopen(path, "r");
  if (!in) return 2;
  while (fscanf(in, "%f %f %f", &y1, &y2, &h) == 3) {
    if (i++ & 1u) y1 += 10.0f;
    deco_corrector_step(&cp, &cs, y1, y2, DECO_SAMPLE_PERIOD_S);
    deco_observer_step(&op, &os, y2, h, DECO_SAMPLE_PERIOD_S);
    printf("%.9g %.9g %.9g %.9g\n", (double)cs.x1, (double)cs.x2, (double)os.x3, (double)os.x4);
  }
  fclose(in);
  return cs.flags || os.flags ? 3 : 0;
}

int main(int argc, char** argv) {
  const deco_corrector_params_t paper_c = DECO_X_CORRECTOR;
  const deco_observer_params_t paper_o = DECO_X_OBSERVER;
  const float ts = DECO_SAMPLE_PERIOD_S;
  if (argc == 3 && strcmp(argv[1], "track") == 0) return track(argv[2]);
  if (argc == 3 && strcmp(argv[1], "trace") == 0) {
    trace_family("paper-trace", &paper_c, &paper_o, argv[2], 0);
    trace_family("paper-trace-jump-every-other-step", &paper_c, &paper_o, argv[2], 1);
    return 0;
  }
  if (argc == 3 && strcmp(argv[1], "random") == 0) {
    const long n = atol(argv[2]);
    static const float alphas[] = {0.02f, 0.05f, 0.3f, 0.6f, 0.9f, 1.0f};
    static const float eps[] = {0.05f, 0.3f, 1.0f, 3.0f};
    char name[64];
    unsigned a, k;
    family_t issue = {0};
    /* The state the semi-implicit step once needed 404 powf for (paper set, Ts = 10 ms). */
    issue.name = "paper-issue-state";
    step_once(&issue, &paper_c, &paper_o, -0x1.32623cp+3f, 0x1.c5f72cp-2f, -0x1.326236p+3f,
              -0x1.06b018p-2f, 0.0f, 0.0f, 0.0f, ts, 1);
    print_family(&issue);
    random_family("paper", &paper_c, &paper_o, n, ts);
    random_family("paper-dt-half", &paper_c, &paper_o, n / 4, 0.5f * ts);
    random_family("paper-dt-double", &paper_c, &paper_o, n / 4, 2.0f * ts);
    /* Other exponents and time scales, the derived constants computed in float. */
    for (a = 0; a < sizeof alphas / sizeof alphas[0]; ++a) {
      for (k = 0; k < sizeof eps / sizeof eps[0]; ++k) {
        deco_corrector_params_t cp;
        deco_observer_params_t op;
        deco_corrector_init(&cp, 1.0f, 30.0f, alphas[a], eps[k], ts, DECO_SEMI_IMPLICIT);
        deco_observer_init(&op, 10.0f, 3.0f, alphas[a], eps[k], DECO_SEMI_IMPLICIT);
        snprintf(name, sizeof name, "alpha-%g-eps-%g", (double)alphas[a], (double)eps[k]);
        random_family(name, &cp, &op, n / 8, ts);
      }
    }
    return 0;
  }
  fprintf(stderr, "usage: solver_stress random N | trace FILE\n");
  return 2;
}
