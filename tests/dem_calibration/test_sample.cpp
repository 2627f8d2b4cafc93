// A small compacted sample: radius expansion reaches the target stress, the Love-Weber stress equals
// the wall stresses at equilibrium, and removing a floating particle changes no force.
#include <gtest/gtest.h>

#include <cmath>

#include "compacted_sample.hpp"

using namespace suffusion::dem;

namespace {
const Scene& packed() {
  static const Scene scene = test_support::compacted_sample(300, 7, 5.0);
  return scene;
}
}  // namespace

TEST(Compaction, RadiusExpansionReachesTargetStress) {
  Scene s = packed();
  s.compute_forces();
  const Measures m = measure(s);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(m.wall_stress[a] / 100e3, 1.0, 0.01) << "axis " << a;
  EXPECT_LT(m.unbalanced, 0.01);
  EXPECT_DOUBLE_EQ(s.law.friction_deg, 35.0);
  EXPECT_LT(m.porosity, 0.5);
  EXPECT_GT(m.coordination, 3.0);
}

TEST(Stress, LoveWeberEqualsWallStressesAtEquilibrium) {
  Scene s = packed();
  s.compute_forces();
  const Measures m = measure(s);
  ASSERT_LT(m.unbalanced, 0.01);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(m.love_weber(a, a) / m.wall_stress[a], 1.0, 0.01) << "axis " << a;
  // And out of equilibrium (a sheared state, walls moving) the two differ; check the measure is not
  // trivially the wall stress: move one wall in by a large step and compare before any relaxation.
  Scene t = packed();
  t.walls.wall[5].position -= 2e-5;
  t.invalidate_forces();
  t.compute_forces();
  const Measures n = measure(t);
  EXPECT_GT(std::abs(n.love_weber(2, 2) / n.wall_stress[2] - 1.0), 0.05);
}

TEST(Removal, FloatingParticleChangesNoForce) {
  Scene s = packed();
  s.compute_forces();
  const std::vector<double> moment = internal_moment_traces(s);
  std::size_t floating = s.particles.size(), loaded = s.particles.size();
  for (std::size_t i = 0; i < moment.size(); ++i) {
    if (moment[i] == 0.0 && floating == s.particles.size()) floating = i;
    if (moment[i] > 0.0 && loaded == s.particles.size()) loaded = i;
  }
  ASSERT_LT(floating, s.particles.size()) << "the sample should hold a floating grain";
  ASSERT_LT(loaded, s.particles.size());
  auto forces_after_removal = [&](std::size_t removed) {
    Scene t = s;
    t.remove_particles({removed});
    t.compute_forces();
    return t;
  };
  const Scene without_floating = forces_after_removal(floating);
  for (std::size_t i = 0, j = 0; i < s.particles.size(); ++i) {
    if (i == floating) continue;
    EXPECT_EQ(s.particles.force[i], without_floating.particles.force[j]) << "particle " << i;
    EXPECT_EQ(s.particles.torque[i], without_floating.particles.torque[j]) << "particle " << i;
    ++j;
  }
  // Control: removing a loaded particle does change forces.
  const Scene without_loaded = forces_after_removal(loaded);
  double change = 0.0;
  for (std::size_t i = 0, j = 0; i < s.particles.size(); ++i) {
    if (i == loaded) continue;
    change += (s.particles.force[i] - without_loaded.particles.force[j]).norm();
    ++j;
  }
  EXPECT_GT(change, 0.0);
}

TEST(InternalMoment, SumEqualsLoveWeberTrace) {
  Scene s = packed();
  s.compute_forces();
  const std::vector<double> moment = internal_moment_traces(s);
  double sum = 0.0;
  for (double x : moment) sum += x;
  const Measures m = measure(s);
  EXPECT_NEAR(sum / s.walls.volume() / m.love_weber.trace(), 1.0, 1e-9);
}
