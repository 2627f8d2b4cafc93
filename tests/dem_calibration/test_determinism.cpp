// Same seed and threads -> identical bytes; other thread counts -> identical too (fixed-order
// reductions); a run restarted from a checkpoint continues bit for bit; corrupted files are refused.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>

#include "suffusion/dem/dem.hpp"

using namespace suffusion::dem;

namespace {
std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::string temporary(const std::string& name) {
  return ::testing::TempDir() + "suffusion_dem_" + name;
}

// Generation and compaction (one thread), then triaxial loading with `threads` threads; the
// checkpoint bytes of the end state. Generation and compaction are deterministic by construction (serial
// RNG, the same fixed-order kernels); the multi-threaded part is kept short so that the test stays fast
// on a loaded machine, where every OpenMP barrier may wait for a descheduled thread.
std::string run(int threads, const std::string& name, std::uint64_t seed = 11) {
  omp_set_num_threads(1);
  GenerationParameters g;
  g.count = 250;
  g.seed = seed;
  Scene s = generate(g);
  CompactionParameters c;
  compact(s, c);
  omp_set_num_threads(threads);
  TriaxialParameters t;
  t.inertial_number = 1e-2;
  t.axial_strain = 0.01;
  triaxial(s, t);
  const std::string path = temporary(name);
  write_checkpoint(s, path);
  return bytes_of(path);
}
}  // namespace

TEST(Determinism, SameSeedSameThreadsSameBytes) {
  const std::string a = run(2, "a.ck");
  const std::string b = run(2, "b.ck");
  ASSERT_GT(a.size(), 1000u);
  EXPECT_TRUE(a == b);
  // Control: another seed gives other bytes.
  EXPECT_FALSE(a == run(2, "c.ck", 12));
}

TEST(Determinism, ThreadCountDoesNotChangeTheTrajectory) {
  const std::string one = run(1, "one.ck");
  const std::string two = run(2, "two.ck");
  EXPECT_TRUE(one == two);
}

TEST(Checkpoint, RestartContinuesBitForBit) {
  omp_set_num_threads(1);
  GenerationParameters g;
  g.count = 200;
  g.seed = 5;
  Scene s = generate(g);
  compact(s, CompactionParameters{});
  TriaxialParameters t;
  t.inertial_number = 1e-2;
  t.axial_strain = 0.004;
  triaxial(s, t);
  const std::string middle = temporary("middle.ck");
  write_checkpoint(s, middle);
  t.axial_strain = 0.008;
  triaxial(s, t);  // continuous run
  const std::string continuous = temporary("continuous.ck");
  write_checkpoint(s, continuous);

  Scene restarted = read_checkpoint(middle);
  EXPECT_EQ(restarted.particles.size(), s.particles.size());
  triaxial(restarted, t);
  const std::string resumed = temporary("resumed.ck");
  write_checkpoint(restarted, resumed);
  EXPECT_TRUE(bytes_of(continuous) == bytes_of(resumed));
  // And it is not trivially equal: the middle state differs from the end state.
  EXPECT_FALSE(bytes_of(middle) == bytes_of(continuous));
}

TEST(Checkpoint, CorruptedOrTruncatedFilesAreRejected) {
  GenerationParameters g;
  g.count = 50;
  Scene s = generate(g);
  const std::string path = temporary("good.ck");
  write_checkpoint(s, path);
  std::string bytes = bytes_of(path);
  const Scene back = read_checkpoint(path);
  EXPECT_EQ(back.particles.position, s.particles.position);
  EXPECT_EQ(back.particles.radius, s.particles.radius);

  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x01;
  const std::string bad = temporary("flipped.ck");
  std::ofstream(bad, std::ios::binary) << flipped;
  EXPECT_THROW(read_checkpoint(bad), CheckpointError);
  const std::string cut = temporary("cut.ck");
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() - 20);
  EXPECT_THROW(read_checkpoint(cut), CheckpointError);
  EXPECT_THROW(read_checkpoint(temporary("missing.ck")), CheckpointError);
}
