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

}  // namespace decotune
