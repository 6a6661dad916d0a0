// Runs 100000 corrector + observer steps of one discretisation on a tracking input, for
// counting the `pow` calls a step costs under callgrind (docs/performance.md):
//
//   valgrind --tool=callgrind --callgrind-out-file=cg.out build/bin/decotune_step_profile rk4
//   callgrind_annotate cg.out | grep -i pow
//
// The input is the regime the estimators fly in: y1 a GPS reading of a 5 m circle held for
// 0.2 s with metres of error, y2 radar velocity with 5 cm/s noise, Ts = 10 ms.
#include <cmath>
#include <cstdio>
#include <string>

#include "decotune/engine/estimators.hpp"
#include "decotune/engine/random.hpp"

int main(int argc, char** argv) {
  using namespace decotune;
  const auto method = parse_discretisation(argc > 1 ? argv[1] : "forward-euler");
  if (!method) {
    std::fprintf(stderr, "usage: %s forward-euler|rk4|semi-implicit\n", argv[0]);
    return 2;
  }
  const SignalCorrector corrector({1.0, 30.0, 0.1, 1.0 / 1.2});
  const UncertaintyObserver observer({20.0, 4.0, 0.6, 1.0 / 1.1});
  CorrectorState c;
  ObserverState o;
  Rng rng(3);
  const double ts = 0.01;
  double y1 = 0.0;
  for (int k = 0; k < 100000; ++k) {
    const double t = k * ts;
    if (k % 20 == 0) y1 = 5.0 * std::sin(0.2 * t) + 3.0 * rng.normal();
    const double y2 = std::cos(0.2 * t) + 0.05 * rng.normal();
    corrector.step(c, y1, y2, ts, *method);
    observer.step(o, y2, -0.2 * std::sin(0.2 * t), ts, *method);
  }
  std::printf("%s: xh1 = %.6f xh4 = %.6f\n", std::string(to_string(*method)).c_str(), c.x1, o.x4);
  return 0;
}
