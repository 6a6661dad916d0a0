// decotune_example.ino: the signal corrector and uncertainty observer on an Arduino (the paper
// flew an Arduino Mega 2560), three position channels at the exported sample period.
//
// Put beside this sketch what `decotune export --format c-header` writes:
//   decotune export --preset tuned.yaml --format c-header --out decotune_example/decotune_params.h
// (decotune_params.h, decotune_estimators.h, decotune_estimators.c); the IDE compiles the .c
// file with the sketch. See docs/firmware.md.
#include "decotune_params.h"

static const deco_corrector_params_t kCorrector[3] = {DECO_X_CORRECTOR, DECO_Y_CORRECTOR,
                                                      DECO_Z_CORRECTOR};
static const deco_observer_params_t kObserver[3] = {DECO_X_OBSERVER, DECO_Y_OBSERVER,
                                                    DECO_Z_OBSERVER};
// Static storage is zero-initialised: every estimate starts at 0, which is a valid start.
static deco_corrector_state_t corrector[3];
static deco_observer_state_t observer[3];

static const unsigned long kPeriodUs = (unsigned long)(DECO_SAMPLE_PERIOD_S * 1e6f + 0.5f);
static unsigned long next_us;
static unsigned long steps;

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

void setup() {
  Serial.begin(115200);
  next_us = micros();
}

void loop() {
  if ((long)(micros() - next_us) < 0) return;  // wait for the next sample time
  next_us += kPeriodUs;
  const float t = (float)steps * DECO_SAMPLE_PERIOD_S;
  for (int axis = 0; axis < 3; ++axis) {
    float y1, y2, h;
    read_sensors(axis, t, &y1, &y2, &h);
    deco_corrector_step(&kCorrector[axis], &corrector[axis], y1, y2, DECO_SAMPLE_PERIOD_S);
    deco_observer_step(&kObserver[axis], &observer[axis], y2, h, DECO_SAMPLE_PERIOD_S);
    if (corrector[axis].flags || observer[axis].flags) {  // a NaN reading was skipped
      Serial.print("sensor fault on axis ");
      Serial.println(axis);
      corrector[axis].flags = 0;
      observer[axis].flags = 0;
    }
  }
  // xh1 (position), xh2 (velocity) and xh4 (uncertainty) of x, twice a second.
  if (steps % 50u == 0u) {
    Serial.print(t);
    Serial.print(' ');
    Serial.print(corrector[0].x1);
    Serial.print(' ');
    Serial.print(corrector[0].x2);
    Serial.print(' ');
    Serial.println(observer[0].x4);
  }
  ++steps;
}
