#pragma once
// Measurement noise models for n1(t) and n2(t) of eq. (11). The paper stresses non-Gaussian
// noise; each model is zero-mean and parameterised by the quantity an engineer reads off a
// datasheet or a log.

#include <cmath>
#include <numbers>
#include <optional>
#include <string_view>

#include "decotune/engine/random.hpp"

namespace decotune {

enum class NoiseKind {
  kNone,            ///< no noise
  kGaussian,        ///< N(0, std^2)
  kLaplace,         ///< Laplace with standard deviation std (scale b = std / sqrt(2))
  kStudentT,        ///< scale * T_dof; standard deviation scale sqrt(dof / (dof - 2)) for dof > 2
  kUniform,         ///< uniform on [-sqrt(3) std, sqrt(3) std]
  kOutlierMixture,  ///< N(0, std^2) with probability 1 - outlier_probability, else N(0,
                    ///< outlier_std^2)
};

/// Names used in presets: "none", "gaussian", "laplace", "student-t", "uniform", "outlier-mixture".
std::string_view to_string(NoiseKind k) noexcept;
std::optional<NoiseKind> parse_noise_kind(std::string_view name) noexcept;

/// One noise model. Units are those of the measurement it corrupts (m for y1, m/s for y2).
struct NoiseModel {
  NoiseKind kind{NoiseKind::kNone};
  double std{0.0};                  ///< standard deviation (gaussian, laplace, uniform, mixture)
  double scale{0.0};                ///< scale of the Student-t
  double dof{3.0};                  ///< degrees of freedom of the Student-t (> 0)
  double outlier_probability{0.0};  ///< probability of an outlier, in [0, 1]
  double outlier_std{0.0};          ///< standard deviation of an outlier

  /// The standard deviation the model has (infinite for a Student-t with dof <= 2).
  [[nodiscard]] double standard_deviation() const noexcept;

  friend bool operator==(const NoiseModel&, const NoiseModel&) = default;
};

/// One draw of the noise from `rng` (inline: it runs at every sensor sample).
inline double sample(const NoiseModel& m, Rng& rng) noexcept {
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
