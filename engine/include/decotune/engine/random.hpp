#pragma once
// Seeded random numbers owned by a run. Every random process of a simulation draws from its own
// stream, derived from the run's seed and a fixed stream id, so a result depends on the seed
// alone: never on thread count, scheduling, or which other processes exist. The transforms are
// written out here (not std::*_distribution, whose algorithms differ between standard
// libraries) so a seed gives the same numbers with every compiler.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>

namespace decotune {

/// SplitMix64 finaliser: a bijective 64-bit mix, used to derive seeds.
constexpr std::uint64_t splitmix64(std::uint64_t x) noexcept {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// Stream ids of the random processes of a run. New processes take new ids; existing ids never
/// change, so adding a process does not alter the draws of the others.
enum class Stream : std::uint64_t {
  kUncertainty = 1,
  kKnownInput = 2,
  kMeasurementError = 3,
  kPositionNoise = 4,
  kVelocityNoise = 5,
  kPositionDropout = 6,
  kVelocityDropout = 7,
  // The quadrotor flight: one stream per channel, from channel_stream().
  kGpsError = 16,
  kGpsNoise = 17,
  kGpsDropout = 18,
  kRadarNoise = 19,
  kRadarDropout = 20,
  kImuError = 21,
  kImuNoise = 22,
  kImuDropout = 23,
  kGyroNoise = 24,
  kGyroDropout = 25,
  kDelta = 26,
};

/// The stream of channel `channel` (0..15) of a per-channel process: distinct from every other
/// process's and channel's stream (the base ids above 15 leave the low four bits free).
constexpr Stream channel_stream(Stream base, std::size_t channel) noexcept {
  return static_cast<Stream>((static_cast<std::uint64_t>(base) << 4) |
                             (static_cast<std::uint64_t>(channel) & 15U));
}

/// xoshiro256** (Blackman and Vigna): fast, 256-bit state, period 2^256 - 1.
class Rng {
 public:
  /// The generator of stream `stream` of the run seeded with `seed`.
  Rng(std::uint64_t seed, Stream stream) noexcept
      : Rng(splitmix64(seed) ^
            splitmix64(static_cast<std::uint64_t>(stream) * 0x2545f4914f6cdd1dULL)) {}

  explicit Rng(std::uint64_t seed) noexcept {
    std::uint64_t x = seed;
    for (auto& w : s_) {
      x = splitmix64(x);
      w = x;
    }
  }

  std::uint64_t next() noexcept {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  /// Uniform on [0, 1), 53 random bits.
  double uniform() noexcept { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

  /// Uniform on (0, 1]: safe to take the logarithm of.
  double uniform_open0() noexcept { return static_cast<double>((next() >> 11) + 1) * 0x1.0p-53; }

  /// Standard normal by the Box-Muller transform (the second value of a pair is kept).
  double normal() noexcept {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double r = std::sqrt(-2.0 * std::log(uniform_open0()));
    const double theta = 2.0 * std::numbers::pi * uniform();
    spare_ = r * std::sin(theta);
    has_spare_ = true;
    return r * std::cos(theta);
  }

  /// Exponential with the given mean (> 0).
  double exponential(double mean) noexcept { return -mean * std::log(uniform_open0()); }

 private:
  static constexpr std::uint64_t rotl(std::uint64_t x, int k) noexcept {
    return (x << k) | (x >> (64 - k));
  }
  std::uint64_t s_[4]{};
  double spare_{0.0};
  bool has_spare_{false};
};

}  // namespace decotune
