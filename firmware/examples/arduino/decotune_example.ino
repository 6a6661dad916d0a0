// decotune_example.ino: the signal corrector and uncertainty observer on an Arduino (the paper
// flew an Arduino Mega 2560), three position channels at the exported sample period.
//
// Put beside this sketch what `decotune export --format c-header` writes:
//   decotune export --preset tuned.yaml --format c-header --out decotune_example/decotune_params.h
// (decotune_params.h, decotune_estimators.h, decotune_estimators.c); the IDE compiles the .c
// file with the sketch. See docs/firmware.md.
//
// Timing. The estimators are stepped once per sample time, on a fixed grid of sample times
// Ts = DECO_SAMPLE_PERIOD_S apart (micros()). A pass that is still running when the next sample
// time comes has overrun, and then the sketch
//  - reports it on Serial: "overrun N: pass P us, period T us, K sample time(s) skipped", with
//    N the overruns so far and P the time the pass took;
//  - skips the sample times it ran over: the next step waits for the first sample time still
//    ahead, so every step is taken at a sample time and its dt is a whole number of periods. It
//    does not run the missed steps in a burst to catch up: that would make the next pass later
//    still, and a loop that does not fit once does not fit then either;
//  - gives that next step the real time since the last step, dt = (K + 1) Ts, so that the
//    estimators' time keeps up with the vehicle's and no time is silently lost.
// On time, dt is exactly the exported Ts. decotune's tuning and `decotune check` hold for that Ts
// only, and a semi-implicit corrector step with another dt costs one powf more: an overrun means
// the loop does not fit (export a longer Ts, use forward Euler, or step fewer channels; see
// docs/firmware.md sections 5 and 6, and `decotune check --target atmega2560`).
#include <stdio.h>

#include "decotune_params.h"

static const deco_corrector_params_t kCorrector[3] = {DECO_X_CORRECTOR, DECO_Y_CORRECTOR,
                                                      DECO_Z_CORRECTOR};
static const deco_observer_params_t kObserver[3] = {DECO_X_OBSERVER, DECO_Y_OBSERVER,
                                                    DECO_Z_OBSERVER};
// Static storage is zero-initialised: every estimate starts at 0, which is a valid start.
static deco_corrector_state_t corrector[3];
static deco_observer_state_t observer[3];

static const unsigned long kPeriodUs = (unsigned long)(DECO_SAMPLE_PERIOD_S * 1e6f + 0.5f);
// Sample times in half a second (at least one): how often the estimates are printed.
static const unsigned long kPrintEvery =
    DECO_SAMPLE_PERIOD_S < 0.5f ? (unsigned long)(0.5f / DECO_SAMPLE_PERIOD_S + 0.5f) : 1ul;
static unsigned long next_us;      // the next sample time (micros())
static unsigned long sample;       // the index of the next sample time: t = sample Ts
static unsigned long periods = 1;  // the sample periods the next step covers: dt = periods Ts
static unsigned long overruns;     // passes that ran past the next sample time, so far

// Replace with the vehicle's sensors: y1 the position reading (m, e.g. GPS), y2 the velocity
// reading (m/s), h the known input of the channel (m/s^2, e.g. thrust / mass along the axis).
// Here: a vehicle circling at 1 rad/s with radius 2 m, read without error.
static void read_sensors(int axis, float t, float* y1, float* y2, float* h) {
  const float phase = axis == 1 ? 1.5707964f : 0.0f;
  const float r = axis == 2 ? 0.0f : 2.0f;
  *y1 = r * sinf(t + phase);
  *y2 = r * cosf(t + phase);
  *h = -r * sinf(t + phase);
}

#ifdef DECO_EXAMPLE_STOP_AFTER_S
// For tests/firmware_arduino_test.cpp only: counts the steps, sums the dt of every step after the
// first (the time from the first step to the last as the estimators see it) and keeps the longest
// pass; after the last step before DECO_EXAMPLE_STOP_AFTER_S seconds it prints a summary and
// stops the CPU (cli, then sleep: the simulator ends there).
#include <avr/sleep.h>
static void count_and_stop(unsigned long start_us, unsigned long end_us, float dt) {
  static unsigned long steps, first_us, longest_us;
  static float stepped_s;
  if (steps++ == 0)
    first_us = start_us;
  else
    stepped_s += dt;
  if (end_us - start_us > longest_us) longest_us = end_us - start_us;
  if (sample * kPeriodUs < (unsigned long)(DECO_EXAMPLE_STOP_AFTER_S * 1e6)) return;
  Serial.print("summary steps ");
  Serial.print(steps);
  Serial.print(" sample_times ");
  Serial.print(sample);
  Serial.print(" overruns ");
  Serial.print(overruns);
  Serial.print(" stepped_us ");
  Serial.print((unsigned long)(stepped_s * 1e6f + 0.5f));
  Serial.print(" elapsed_us ");
  Serial.print(start_us - first_us);
  Serial.print(" longest_pass_us ");
  Serial.println(longest_us);
  Serial.flush();
  cli();
  sleep_enable();
  sleep_cpu();
}
#endif

void setup() {
  Serial.begin(115200);
  next_us = micros();
}

void loop() {
  const unsigned long start = micros();
  if ((long)(start - next_us) < 0) return;  // wait for the next sample time
  const float t = (float)sample * DECO_SAMPLE_PERIOD_S;
  const float dt = (float)periods * DECO_SAMPLE_PERIOD_S;  // Ts, or more after an overrun
  for (int axis = 0; axis < 3; ++axis) {
    float y1, y2, h;
    read_sensors(axis, t, &y1, &y2, &h);
    deco_corrector_step(&kCorrector[axis], &corrector[axis], y1, y2, dt);
    deco_observer_step(&kObserver[axis], &observer[axis], y2, h, dt);
    if (corrector[axis].flags || observer[axis].flags) {  // a NaN reading was skipped
      Serial.print("sensor fault on axis ");
      Serial.println(axis);
      corrector[axis].flags = 0;
      observer[axis].flags = 0;
    }
  }
  // xh1 (position), xh2 (velocity) and xh4 (uncertainty) of x, twice a second (when this step
  // covers a multiple of half a second).
  if (sample % kPrintEvery < periods) {
    Serial.print(t);
    Serial.print(' ');
    Serial.print(corrector[0].x1);
    Serial.print(' ');
    Serial.print(corrector[0].x2);
    Serial.print(' ');
    Serial.println(observer[0].x4);
  }
  next_us += kPeriodUs;
  ++sample;
  periods = 1;
  const unsigned long end = micros();
  if ((long)(end - next_us) >= 0) {  // overrun: the next sample time has passed already
    const unsigned long skipped = 1 + (end - next_us) / kPeriodUs;
    next_us += skipped * kPeriodUs;  // resynchronise: wait for the first sample time ahead
    sample += skipped;
    periods += skipped;  // and step through the skipped ones then
    ++overruns;
    char line[80];
    snprintf(line, sizeof line,
             "overrun %lu: pass %lu us, period %lu us, %lu sample time(s) skipped", overruns,
             end - start, kPeriodUs, skipped);
    Serial.println(line);
  }
#ifdef DECO_EXAMPLE_STOP_AFTER_S
  count_and_stop(start, end, dt);
#endif
}
