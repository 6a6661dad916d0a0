#include "decotune/engine/noise.hpp"

#include <cmath>
#include <limits>

namespace decotune {

double NoiseModel::standard_deviation() const noexcept {
  switch (kind) {
    case NoiseKind::kNone:
      return 0.0;
    case NoiseKind::kGaussian:
    case NoiseKind::kLaplace:
    case NoiseKind::kUniform:
      return std;
    case NoiseKind::kStudentT:
      return dof > 2.0 ? scale * std::sqrt(dof / (dof - 2.0))
                       : std::numeric_limits<double>::infinity();
    case NoiseKind::kOutlierMixture:
      return std::sqrt((1.0 - outlier_probability) * std * std +
                       outlier_probability * outlier_std * outlier_std);
  }
  return 0.0;
}

double sample(const NoiseModel& m, Rng& rng) noexcept {
  switch (m.kind) {
    case NoiseKind::kNone:
      return 0.0;
    case NoiseKind::kGaussian:
      return m.std * rng.normal();
    case NoiseKind::kLaplace: {
      // An exponential magnitude with scale b = std / sqrt(2) and a random sign.
      const double magnitude = -(m.std / std::numbers::sqrt2) * std::log(rng.uniform_open0());
      return (rng.next() >> 63) ? magnitude : -magnitude;
    }
    case NoiseKind::kStudentT: {
      // Bailey's polar method (Math. Comp. 62, 1994): exact for every dof > 0.
      double u, w;
      do {
        u = 2.0 * rng.uniform() - 1.0;
        const double v = 2.0 * rng.uniform() - 1.0;
        w = u * u + v * v;
      } while (w >= 1.0 || w == 0.0);
      return m.scale * u * std::sqrt(m.dof * (std::pow(w, -2.0 / m.dof) - 1.0) / w);
    }
    case NoiseKind::kUniform:
      return m.std * std::numbers::sqrt3 * (2.0 * rng.uniform() - 1.0);
    case NoiseKind::kOutlierMixture: {
      const bool outlier = rng.uniform() < m.outlier_probability;
      return (outlier ? m.outlier_std : m.std) * rng.normal();
    }
  }
  return 0.0;
}

}  // namespace decotune
