// Seed sets for Monte-Carlo runs: reproducible, and training and validation disjoint.
#include "decotune/tuning/seeds.hpp"

#include <gtest/gtest.h>

#include <set>

namespace decotune::tuning {
namespace {

TEST(Seeds, AreReproducibleAndTheRolesDisjoint) {
  const auto training = make_seeds(42, SeedRole::kTraining, 1000);
  const auto validation = make_seeds(42, SeedRole::kValidation, 1000);
  EXPECT_EQ(training, make_seeds(42, SeedRole::kTraining, 1000));
  std::set<std::uint64_t> all(training.begin(), training.end());
  EXPECT_EQ(all.size(), 1000u) << "seeds within a set repeat";
  for (auto s : validation)
    EXPECT_EQ(all.count(s), 0u) << "a validation seed is also a training seed";
  EXPECT_NE(make_seeds(43, SeedRole::kTraining, 3), make_seeds(42, SeedRole::kTraining, 3));
  EXPECT_TRUE(make_seeds(1, SeedRole::kTraining, 0).empty());
}

}  // namespace
}  // namespace decotune::tuning
