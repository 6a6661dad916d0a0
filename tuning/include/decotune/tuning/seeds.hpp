#pragma once
// Seed sets for Monte-Carlo evaluation. A tuning run optimises on one set and validates on a
// disjoint one, so over-fitting to particular noise realisations shows.

#include <cstdint>
#include <vector>

#include "decotune/engine/random.hpp"

namespace decotune::tuning {

/// Which role a seed set plays; the roles draw from disjoint seed sequences.
enum class SeedRole : std::uint64_t { kTraining = 0, kValidation = 1 };

/// `count` run seeds for `role`, derived from `base_seed`. The same arguments give the same
/// seeds; the training and validation sets of one base seed never share a seed (the derivation
/// is a bijection of (role, index) for a fixed base seed).
inline std::vector<std::uint64_t> make_seeds(std::uint64_t base_seed, SeedRole role, int count) {
  std::vector<std::uint64_t> seeds;
  seeds.reserve(count > 0 ? static_cast<std::size_t>(count) : 0);
  for (int i = 0; i < count; ++i) {
    // (role, i) -> index is injective for i < 2^63, and splitmix64 is a bijection.
    const std::uint64_t index =
        (static_cast<std::uint64_t>(i) << 1) | static_cast<std::uint64_t>(role);
    seeds.push_back(splitmix64(base_seed ^ splitmix64(index)));
  }
  return seeds;
}

}  // namespace decotune::tuning
