// A generated and compacted sample for the DEM tests, made once per test executable and copied by
// each test that changes it.
#pragma once

#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>

#include "suffusion/dem/dem.hpp"

namespace suffusion::dem::test_support {
inline Scene compacted_sample(std::size_t count, std::uint64_t seed, double compaction_friction_deg) {
  GenerationParameters g;
  g.count = count;
  g.seed = seed;
  Scene s = generate(g);
  CompactionParameters c;
  c.compaction_friction_deg = compaction_friction_deg;
  EXPECT_TRUE(compact(s, c).converged);
  return s;
}
}  // namespace suffusion::dem::test_support
