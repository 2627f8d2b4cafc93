#pragma once
// Particle size distributions and the seeded random numbers used to draw from them.
#include <cstdint>
#include <string>
#include <vector>

namespace suffusion::dem {

// Portable uniform random numbers (splitmix64): same seed, same sequence on every platform.
class Random {
 public:
  explicit Random(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next();
  double uniform();  // [0, 1)
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

 private:
  std::uint64_t state_;
};

// A grading: a table of diameters (ascending) and mass percentages passing (0..100, ascending).
// Diameters are drawn so that the mass distribution follows the table (uniform in diameter within a
// bin of the number distribution derived from the mass table).
struct Grading {
  std::vector<double> diameter;
  std::vector<double> percent_passing;

  // Default: uniform in diameter between d_min and d_max = 3 d_min (number distribution).
  static Grading uniform_diameter(double d_min, double d_max);
  // Yade's TriaxialTest: radius uniform in r_mean (1 +- spread).
  static Grading uniform_radius(double r_mean, double spread);
  // CSV "diameter,percent_passing" (header optional). Throws std::invalid_argument naming the reason.
  static Grading from_csv(const std::string& path);

  // n diameters; `number_uniform` marks the analytic uniform-in-diameter case.
  std::vector<double> sample(std::size_t count, Random& random) const;
  bool number_uniform = false;
};

}  // namespace suffusion::dem
