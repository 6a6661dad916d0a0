/* cost_probe.c: the cost of each operation of the estimators' steps on a target, for the cost
 * model of docs/firmware.md section 6:
 *   - powf's worst time over a sweep of x from 1e-30 to 1e4 and the exponents the estimators use
 *     (alpha_c, rho, 1/alpha_c, 1/(1 - alpha_c), alpha_o of the paper preset and of other sets),
 *     and sqrtf's worst over 1e-38 to 1e8;
 *   - for every step of every scheme of both estimators over random and adversarial states, the
 *     time of the step (firmware/decotune_estimators.c as it is) minus the time of the powf and
 *     sqrtf calls it made (their arguments recorded by a second build of the same file,
 *     probe_counted.c, and each call timed again on its own): the step's other work, tabulated
 *     against the number of evaluations of the semi-implicit equation.
 * Output, one record a line: "unit", "powf_sweep", "powf_insitu", "sqrtf_sweep", "sqrtf_insitu",
 * "agg <estimator> <scheme> <evaluations> <steps> <min other> <max other> <max step>",
 * "mismatch <n>", "done". Times are in the target's unit (AVR: cycles of Timer1; Cortex-M4 under
 * QEMU: SysTick ticks, converted by the test; host: ns times the repeat count). */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "decotune_params.h"

void counted_corrector_step(const deco_corrector_params_t* p, deco_corrector_state_t* s, float y1,
                            float y2, float dt);
void counted_observer_step(const deco_observer_params_t* p, deco_observer_state_t* s, float y2,
                           float h, float dt);

#ifndef PROBE_STATES
#define PROBE_STATES 200 /* per parameter set */
#endif

/* ---- the platform: a timer and a character output ---------------------------------------- */
#if defined(__AVR__)
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>
static void out_char(char c) {
  loop_until_bit_is_set(UCSR0A, UDRE0);
  UDR0 = (uint8_t)c;
}
static volatile uint16_t overflows;
ISR(TIMER1_OVF_vect) { ++overflows; }
static uint32_t now(void) {
  uint8_t sreg = SREG;
  cli();
  uint16_t t = TCNT1;
  uint16_t ov = overflows;
  if ((TIFR1 & _BV(TOV1)) && t < 0x8000u) ++ov;
  SREG = sreg;
  return ((uint32_t)ov << 16) | t;
}
static void platform_init(void) {
  UCSR0B = _BV(TXEN0);
  TCCR1A = 0;
  TCCR1B = _BV(CS10); /* one count per CPU cycle */
  TIMSK1 = _BV(TOIE1);
  sei();
}
static void platform_end(void) {
  cli();
  sleep_enable();
  sleep_cpu();
}
#define UNIT "avr-cycles"
#define REPEAT 1
#define TRIES 1
#elif defined(PROBE_M4)
/* SysTick on the processor clock, counting down over 24 bits; QEMU's -icount makes its ticks a
 * fixed number per instruction. Output through semihosting. */
#define SYST_CSR (*(volatile uint32_t*)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t*)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t*)0xE000E018u)
static int semihost(int op, const void* arg) {
  register int r0 __asm__("r0") = op;
  register const void* r1 __asm__("r1") = arg;
  __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}
static char line_buf[128];
static unsigned line_len;
static void out_char(char c) {
  line_buf[line_len++] = c;
  if (c == '\n' || line_len == sizeof line_buf - 1) {
    line_buf[line_len] = 0;
    semihost(0x04, line_buf); /* SYS_WRITE0 */
    line_len = 0;
  }
}
/* Elapsed ticks, counting up, modulo 2^24 (the caller masks differences). */
static uint32_t now(void) { return 0xFFFFFFu - SYST_CVR; }
static void platform_init(void) {
  SYST_RVR = 0xFFFFFFu;
  SYST_CVR = 0;
  SYST_CSR = 5u; /* enable, processor clock, no interrupt */
}
static void platform_end(void) {
  static const uint32_t args[2] = {0x20026u, 0u}; /* ADP_Stopped_ApplicationExit */
  semihost(0x20, args);                           /* SYS_EXIT_EXTENDED */
  semihost(0x18, (const void*)0x20026u);          /* SYS_EXIT */
  for (;;) {
  }
}
#define UNIT "m4-systick-ticks"
#define REPEAT 1
#define TRIES 1
#define TICK_MASK 0xFFFFFFu
#else
#include <stdio.h>
#include <time.h>
static void out_char(char c) { putchar(c); }
static uint32_t now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (uint32_t)((uint64_t)t.tv_sec * 1000000000u + (uint64_t)t.tv_nsec);
}
static void platform_init(void) {}
static void platform_end(void) {}
#define UNIT "host-ns"
#define REPEAT 64 /* each timed block runs 64 times; the least of 7 tries is kept */
#define TRIES 7
#endif
#ifndef TICK_MASK
#define TICK_MASK 0xFFFFFFFFu
#endif

static void out_str(const char* s) {
  while (*s) out_char(*s++);
}
static void out_u32(uint32_t v) {
  char b[11];
  int n = 0;
  do {
    b[n++] = (char)('0' + v % 10u);
    v /= 10u;
  } while (v);
  while (n) out_char(b[--n]);
}
static void out_hex(uint32_t v) {
  int i;
  for (i = 28; i >= 0; i -= 4) out_char("0123456789abcdef"[(v >> i) & 15u]);
}
static uint32_t bits(float f) {
  uint32_t u;
  memcpy(&u, &f, sizeof u);
  return u;
}
static void out_fields(const char* tag, uint32_t a, uint32_t b, uint32_t c) {
  out_str(tag);
  out_char(' ');
  out_u32(a);
  out_char(' ');
  out_hex(b);
  out_char(' ');
  out_hex(c);
  out_char('\n');
}

/* ---- timing -------------------------------------------------------------------------------- */
static uint32_t overhead;
/* The least over TRIES of the time of REPEAT runs of stmt, the timer's own cost taken off. */
#define TIME(result, stmt)                               \
  do {                                                   \
    uint32_t best_ = 0xFFFFFFFFu, d_;                    \
    int try_, rep_;                                      \
    for (try_ = 0; try_ < TRIES; ++try_) {               \
      const uint32_t t0_ = now();                        \
      for (rep_ = 0; rep_ < REPEAT; ++rep_) {            \
        stmt;                                            \
      }                                                  \
      d_ = (now() - t0_) & TICK_MASK;                    \
      if (d_ < best_) best_ = d_;                        \
    }                                                    \
    (result) = best_ > overhead ? best_ - overhead : 0u; \
  } while (0)

static volatile float sink;
/* The arguments of a timed call, read inside the timed block (a few loads, counted with it). */
static volatile float arg_x, arg_a;

/* The power function the steps call: powf, or with PROBE_FAST_POW (a build with DECO_FAST_POW)
 * deco_fast_powf, exposed by probe_fast_pow.c. */
#ifdef PROBE_FAST_POW
float probe_fast_powf(float x, float a);
#define PROBE_POW probe_fast_powf
#else
#define PROBE_POW powf
#endif

/* ---- recording wrappers of probe_counted.c ------------------------------------------------- */
#define MAX_CALLS 64
static float pw_x[MAX_CALLS], pw_a[MAX_CALLS], sq_x[MAX_CALLS];
static uint8_t n_pw, n_sq;
float probe_powf(float x, float a) {
  if (n_pw < MAX_CALLS) {
    pw_x[n_pw] = x;
    pw_a[n_pw] = a;
  }
  ++n_pw;
  return PROBE_POW(x, a);
}
float probe_sqrtf(float x) {
  if (n_sq < MAX_CALLS) sq_x[n_sq] = x;
  ++n_sq;
  return sqrtf(x);
}

static uint32_t powf_insitu, sqrtf_insitu;
/* The time of the recorded calls, each timed on its own. */
static uint32_t time_recorded_calls(void) {
  uint32_t sum = 0, t;
  uint8_t i;
  for (i = 0; i < n_pw && i < MAX_CALLS; ++i) {
    const float x = pw_x[i], a = pw_a[i];
    arg_x = x;
    arg_a = a;
    TIME(t, sink = PROBE_POW(arg_x, arg_a));
    if (t > powf_insitu) powf_insitu = t;
    sum += t;
  }
  for (i = 0; i < n_sq && i < MAX_CALLS; ++i) {
    const float x = sq_x[i];
    arg_x = x;
    TIME(t, sink = sqrtf(arg_x));
    if (t > sqrtf_insitu) sqrtf_insitu = t;
    sum += t;
  }
  return sum;
}

/* ---- the table of the steps' other work ---------------------------------------------------- */
#define MAX_EVALS 25
typedef struct {
  uint16_t steps;
  uint32_t min_other, max_other, max_step;
} cell_t;
static cell_t table[2][3][MAX_EVALS]; /* [corrector, observer][scheme][evaluations] */
static uint16_t mismatches;

static void record(int est, int scheme, int evals, uint32_t step, uint32_t calls) {
  cell_t* c;
  const uint32_t other = step > calls ? step - calls : 0u;
  if (evals >= MAX_EVALS) evals = MAX_EVALS - 1;
  c = &table[est][scheme][evals];
  if (c->steps == 0 || other < c->min_other) c->min_other = other;
  if (other > c->max_other) c->max_other = other;
  if (step > c->max_step) c->max_step = step;
  ++c->steps;
}

static void corrector_step(const deco_corrector_params_t* p, const deco_corrector_state_t* s0,
                           float y1, float y2, float dt) {
  deco_corrector_state_t a = *s0, b = *s0, w;
  uint32_t step, calls;
  int evals;
  n_pw = n_sq = 0;
  counted_corrector_step(p, &a, y1, y2, dt);
  TIME(step, (w = *s0, deco_corrector_step(p, &w, y1, y2, dt)));
  b = w;
  if (bits(a.x1) != bits(b.x1) || bits(a.x2) != bits(b.x2) || a.flags != b.flags) ++mismatches;
  evals = p->scheme == DECO_SEMI_IMPLICIT ? n_pw / 2 : 0;
  calls = time_recorded_calls();
  record(0, p->scheme, evals, step, calls);
}

static void observer_step(const deco_observer_params_t* p, const deco_observer_state_t* s0,
                          float y2, float h, float dt) {
  deco_observer_state_t a = *s0, b = *s0, w;
  uint32_t step, calls;
  int evals;
  n_pw = n_sq = 0;
  counted_observer_step(p, &a, y2, h, dt);
  TIME(step, (w = *s0, deco_observer_step(p, &w, y2, h, dt)));
  b = w;
  if (bits(a.x3) != bits(b.x3) || bits(a.x4) != bits(b.x4) || a.flags != b.flags) ++mismatches;
  evals = (p->scheme == DECO_SEMI_IMPLICIT && n_sq > 0) ? n_sq - 1 : 0;
  calls = time_recorded_calls();
  record(1, p->scheme, evals, step, calls);
}

/* ---- states -------------------------------------------------------------------------------- */
static uint32_t rng = 12345u;
static float uniform(void) { /* [0, 1) */
  rng = rng * 1664525u + 1013904223u;
  return (float)(rng >> 8) * (1.0f / 16777216.0f);
}
static float centred(float half_width) { return (2.0f * uniform() - 1.0f) * half_width; }
static float log_scale(void) { return powf(10.0f, -8.0f * uniform()); }

/* Random and adversarial states (as tests/firmware_stress/solver_stress.c): estimates off by up
 * to 20 m and 10 m/s on scales from 1 to 1e-8, one kink, both kinks, and jumps. */
typedef struct {
  float x1, x2, y1, y2, x3, x4, h;
} probe_state_t;
static probe_state_t random_state(float dt) {
  probe_state_t st;
  const int kind = (int)(uniform() * 6.0f);
  st.y1 = centred(20.0f);
  st.y2 = centred(10.0f);
  st.x1 = st.y1 + centred(20.0f * log_scale());
  st.x2 = st.y2 + centred(10.0f * log_scale());
  st.x3 = st.y2 + centred(10.0f * log_scale());
  st.x4 = centred(20.0f);
  st.h = centred(20.0f);
  switch (kind) {
    case 1:
      st.x1 = st.y1 - dt * st.y2 + centred(1e-6f);
      break;
    case 2:
      st.x2 = st.y2 * (1.0f + centred(1e-6f));
      break;
    case 3:
      st.x1 = st.y1 - dt * st.y2 + centred(1e-6f);
      st.x2 = st.y2 + centred(1e-7f);
      break;
    case 4:
      st.x1 = st.y1 + centred(20.0f);
      break;
    case 5:
      st.x2 = st.y2 + centred(10.0f);
      break;
    default:
      break;
  }
  return st;
}

/* Every scheme of both estimators from one state. */
static void run_state(deco_corrector_params_t cp, deco_observer_params_t op,
                      const probe_state_t* st, int which) {
  static const uint8_t schemes[3] = {DECO_FORWARD_EULER, DECO_RK4, DECO_SEMI_IMPLICIT};
  deco_corrector_state_t cs = DECO_CORRECTOR_STATE_INIT;
  deco_observer_state_t os = DECO_OBSERVER_STATE_INIT;
  int s;
  cs.x1 = st->x1;
  cs.x2 = st->x2;
  os.x3 = st->x3;
  os.x4 = st->x4;
  for (s = 0; s < 3; ++s) {
    cp.scheme = op.scheme = schemes[s];
    if (which & 1) corrector_step(&cp, &cs, st->y1, st->y2, cp.ts);
    if (which & 2) observer_step(&op, &os, st->y2, st->h, cp.ts);
  }
}

/* The parameter sets: the preset's distinct channels, then other exponents and time scales. */
#define MAX_SETS 16
static deco_corrector_params_t set_c[MAX_SETS];
static deco_observer_params_t set_o[MAX_SETS];
static unsigned n_sets, n_preset_sets;
static void make_sets(void) {
  static const deco_corrector_params_t kC[6] = {DECO_X_CORRECTOR,     DECO_Y_CORRECTOR,
                                                DECO_Z_CORRECTOR,     DECO_PSI_CORRECTOR,
                                                DECO_THETA_CORRECTOR, DECO_PHI_CORRECTOR};
  static const deco_observer_params_t kO[6] = {DECO_X_OBSERVER,     DECO_Y_OBSERVER,
                                               DECO_Z_OBSERVER,     DECO_PSI_OBSERVER,
                                               DECO_THETA_OBSERVER, DECO_PHI_OBSERVER};
  static const float alphas[] = {0.02f, 0.3f, 0.6f, 0.9f};
  static const float eps[] = {0.05f, 1.0f};
  unsigned a, k, c, j;
  for (c = 0; c < 6; ++c) {
    int seen = 0;
    for (j = 0; j < n_sets; ++j)
      seen |= memcmp(&kC[c], &set_c[j], sizeof kC[c]) == 0 &&
              memcmp(&kO[c], &set_o[j], sizeof kO[c]) == 0;
    if (seen) continue;
    set_c[n_sets] = kC[c];
    set_o[n_sets] = kO[c];
    ++n_sets;
  }
  n_preset_sets = n_sets;
  for (a = 0; a < sizeof alphas / sizeof alphas[0]; ++a) {
    for (k = 0; k < sizeof eps / sizeof eps[0]; ++k) {
      deco_corrector_init(&set_c[n_sets], 1.0f, 30.0f, alphas[a], eps[k], DECO_SAMPLE_PERIOD_S,
                          DECO_SEMI_IMPLICIT);
      deco_observer_init(&set_o[n_sets], 10.0f, 3.0f, alphas[a], eps[k], DECO_SEMI_IMPLICIT);
      ++n_sets;
    }
  }
}

/* States that use the most evaluations, found on the host by `search` (adversarial.h, written
 * by the test): {set, x1, x2, y1, y2, x3, x4, h}. */
typedef struct {
  uint8_t set;
  probe_state_t st;
} adversarial_t;
#ifdef PROBE_ADVERSARIAL
#include "adversarial.h"
#else
static const adversarial_t kAdversarialC[1] = {{0, {0, 0, 0, 0, 0, 0, 0}}};
static const adversarial_t kAdversarialO[1] = {{0, {0, 0, 0, 0, 0, 0, 0}}};
#define N_ADVERSARIAL 0
#endif

/* ---- the sweeps ---------------------------------------------------------------------------- */
static void sweep(void) {
  static const float alphas[] = {0.1f, 0.6f, 0.02f, 0.05f, 0.3f, 0.9f, 1.0f};
  uint32_t worst = 0, t;
  float wx = 0, wa = 0;
  unsigned i;
  int k;
  for (i = 0; i < sizeof alphas / sizeof alphas[0]; ++i) {
    const float al = alphas[i];
    const float ex[4] = {al, al / (2.0f - al), 1.0f / al, al < 1.0f ? 1.0f / (1.0f - al) : 1.0f};
    int j;
    for (j = 0; j < 4; ++j) {
      const float a = ex[j];
      for (k = -300; k <= 40; ++k) { /* x = 10^(k/10): 1e-30 to 1e4 */
        const float x = powf(10.0f, (float)k * 0.1f) * (1.0f + 0.37f * uniform());
        arg_x = x;
        arg_a = a;
        TIME(t, sink = PROBE_POW(arg_x, arg_a));
        if (t > worst) worst = t, wx = x, wa = a;
      }
      for (k = 0; k < 64; ++k) { /* around 1 */
        const float x = 0.25f + (float)k * (3.75f / 64.0f);
        arg_x = x;
        arg_a = a;
        TIME(t, sink = PROBE_POW(arg_x, arg_a));
        if (t > worst) worst = t, wx = x, wa = a;
      }
    }
  }
  out_fields("powf_sweep", worst, bits(wx), bits(wa));
  worst = 0;
  for (k = -380; k <= 80; ++k) { /* 1e-38 to 1e8 */
    const float x = powf(10.0f, (float)k * 0.1f) * (1.0f + 0.37f * uniform());
    arg_x = x;
    TIME(t, sink = sqrtf(arg_x));
    if (t > worst) worst = t, wx = x;
  }
  out_fields("sqrtf_sweep", worst, bits(wx), 0u);
}

#if !defined(__AVR__) && !defined(PROBE_M4)
#include <stdlib.h>
/* Host only: the states of n random ones per set with the most evaluations of the semi-implicit
 * corrector and observer, printed as adversarial.h. */
#define KEEP 24
static void search(long n) {
  adversarial_t best_c[KEEP], best_o[KEEP];
  int score_c[KEEP], score_o[KEEP];
  unsigned set;
  long i;
  int j;
  for (j = 0; j < KEEP; ++j) score_c[j] = score_o[j] = -1;
  for (set = 0; set < n_sets; ++set) {
    for (i = 0; i < n; ++i) {
      adversarial_t a;
      deco_corrector_params_t cp = set_c[set];
      deco_observer_params_t op = set_o[set];
      deco_corrector_state_t cs = DECO_CORRECTOR_STATE_INIT;
      deco_observer_state_t os = DECO_OBSERVER_STATE_INIT;
      int worst = 0;
      a.set = (uint8_t)set;
      a.st = random_state(cp.ts);
      cs.x1 = a.st.x1;
      cs.x2 = a.st.x2;
      os.x3 = a.st.x3;
      os.x4 = a.st.x4;
      cp.scheme = op.scheme = DECO_SEMI_IMPLICIT;
      n_pw = n_sq = 0;
      counted_corrector_step(&cp, &cs, a.st.y1, a.st.y2, cp.ts);
      for (j = 1; j < KEEP; ++j)
        if (score_c[j] < score_c[worst]) worst = j;
      if (n_pw > score_c[worst]) score_c[worst] = n_pw, best_c[worst] = a;
      n_pw = n_sq = 0;
      counted_observer_step(&op, &os, a.st.y2, a.st.h, cp.ts);
      worst = 0;
      for (j = 1; j < KEEP; ++j)
        if (score_o[j] < score_o[worst]) worst = j;
      if (n_sq > score_o[worst]) score_o[worst] = n_sq, best_o[worst] = a;
    }
  }
  printf("/* The states with the most evaluations of %ld random ones per set. */\n", n);
  printf("#define N_ADVERSARIAL %d\n", KEEP);
  for (i = 0; i < 2; ++i) {
    const adversarial_t* b = i == 0 ? best_c : best_o;
    const int* sc = i == 0 ? score_c : score_o;
    printf("static const adversarial_t kAdversarial%c[%d] = {\n", i == 0 ? 'C' : 'O', KEEP);
    for (j = 0; j < KEEP; ++j)
      printf("  {%u, {%af, %af, %af, %af, %af, %af, %af}}, /* %d calls */\n", b[j].set,
             (double)b[j].st.x1, (double)b[j].st.x2, (double)b[j].st.y1, (double)b[j].st.y2,
             (double)b[j].st.x3, (double)b[j].st.x4, (double)b[j].st.h, sc[j]);
    printf("};\n");
  }
}
#endif

int main(int argc, char** argv) {
  unsigned set;
  int e, s, i;
  uint32_t t0, t1;
  (void)argc;
  (void)argv;
  platform_init();
  make_sets();
#if !defined(__AVR__) && !defined(PROBE_M4)
  if (argc == 3 && strcmp(argv[1], "search") == 0) {
    search(atol(argv[2]));
    return 0;
  }
#endif
  overhead = 0xFFFFFFFFu;
  for (i = 0; i < 16; ++i) { /* the least cost of reading the timer twice */
    t0 = now();
    t1 = now();
    if (((t1 - t0) & TICK_MASK) < overhead) overhead = (t1 - t0) & TICK_MASK;
  }
  {
    uint32_t empty;
    TIME(empty, sink = 0.0f); /* the loop's own cost (host) */
    overhead += empty;
  }
  out_str("unit " UNIT " repeat ");
  out_u32(REPEAT);
  out_str(" overhead ");
  out_u32(overhead);
  out_str(" sets ");
  out_u32(n_sets);
  out_char('\n');
#ifdef PROBE_M4
  { /* ticks per instruction: a loop of 1 + 2 x 4096 instructions */
    uint32_t start = now(), ticks;
    __asm__ volatile("mov r0, #4096\n1: subs r0, r0, #1\n bne 1b" ::: "r0", "cc");
    ticks = ((now() - start) & TICK_MASK) - overhead;
    out_str("calibration ");
    out_u32(ticks);
    out_str(" ticks for 8193 instructions\n");
  }
#endif
  sweep();
  for (set = 0; set < n_sets; ++set) {
    for (i = 0; i < (set < n_preset_sets ? PROBE_STATES : PROBE_STATES / 2); ++i) {
      const probe_state_t st = random_state(set_c[set].ts);
      run_state(set_c[set], set_o[set], &st, 3);
    }
  }
  for (i = 0; i < N_ADVERSARIAL; ++i) {
    run_state(set_c[kAdversarialC[i].set], set_o[kAdversarialC[i].set], &kAdversarialC[i].st, 1);
    run_state(set_c[kAdversarialO[i].set], set_o[kAdversarialO[i].set], &kAdversarialO[i].st, 2);
  }
  out_fields("powf_insitu", powf_insitu, 0u, 0u);
  out_fields("sqrtf_insitu", sqrtf_insitu, 0u, 0u);
  for (e = 0; e < 2; ++e) {
    for (s = 0; s < 3; ++s) {
      int n;
      for (n = 0; n < MAX_EVALS; ++n) {
        const cell_t* cl = &table[e][s][n];
        if (cl->steps == 0) continue;
        out_str("agg ");
        out_u32((uint32_t)e);
        out_char(' ');
        out_u32((uint32_t)s);
        out_char(' ');
        out_u32((uint32_t)n);
        out_char(' ');
        out_u32(cl->steps);
        out_char(' ');
        out_u32(cl->min_other);
        out_char(' ');
        out_u32(cl->max_other);
        out_char(' ');
        out_u32(cl->max_step);
        out_char('\n');
      }
    }
  }
  out_str("mismatch ");
  out_u32(mismatches);
  out_str("\ndone\n");
  platform_end();
  return 0;
}
