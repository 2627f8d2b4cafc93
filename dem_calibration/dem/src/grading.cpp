#include "suffusion/dem/grading.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace suffusion::dem {

std::uint64_t Random::next() {
  std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

double Random::uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }

Grading Grading::uniform_diameter(double d_min, double d_max) {
  Grading g;
  g.number_uniform = true;
  g.diameter = {d_min, d_max};
  // Mass passing for a uniform number distribution: (d^4 - d_min^4) / (d_max^4 - d_min^4).
  g.percent_passing = {0.0, 100.0};
  return g;
}

Grading Grading::uniform_radius(double r_mean, double spread) {
  return uniform_diameter(2.0 * r_mean * (1.0 - spread), 2.0 * r_mean * (1.0 + spread));
}

Grading Grading::from_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot open grading file");
  Grading g;
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.empty() || line[0] == '#') continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream fields(line);
    double d, passing;
    if (!(fields >> d >> passing)) {
      if (line_number == 1) continue;  // header
      throw std::invalid_argument(path + ": line " + std::to_string(line_number) +
                                  ": expected 'diameter,percent_passing'");
    }
    if (!(d > 0.0) || passing < 0.0 || passing > 100.0)
      throw std::invalid_argument(path + ": line " + std::to_string(line_number) +
                                  ": diameter must be > 0 and percent_passing in [0, 100]");
    if (!g.diameter.empty() && (d <= g.diameter.back() || passing < g.percent_passing.back()))
      throw std::invalid_argument(path + ": line " + std::to_string(line_number) +
                                  ": diameters must increase and percent_passing must not decrease");
    g.diameter.push_back(d);
    g.percent_passing.push_back(passing);
  }
  if (g.diameter.size() < 2 || g.percent_passing.front() > 0.0 || g.percent_passing.back() < 100.0)
    throw std::invalid_argument(path + ": need at least two rows from 0 to 100 percent passing");
  return g;
}

std::vector<double> Grading::sample(std::size_t count, Random& random) const {
  std::vector<double> out(count);
  if (number_uniform) {
    for (double& d : out) d = random.uniform(diameter.front(), diameter.back());
    return out;
  }
  // Number fraction of each bin: mass fraction / mean particle mass in the bin (d^3 at mid-bin).
  const std::size_t bins = diameter.size() - 1;
  std::vector<double> weight(bins), cumulative(bins + 1, 0.0);
  for (std::size_t b = 0; b < bins; ++b) {
    const double mass = percent_passing[b + 1] - percent_passing[b];
    const double mid = 0.5 * (diameter[b] + diameter[b + 1]);
    weight[b] = mass / (mid * mid * mid);
    cumulative[b + 1] = cumulative[b] + weight[b];
  }
  for (double& d : out) {
    const double u = random.uniform() * cumulative[bins];
    std::size_t b = static_cast<std::size_t>(std::upper_bound(cumulative.begin(), cumulative.end(), u) -
                                             cumulative.begin());
    b = std::min(bins, std::max<std::size_t>(1, b)) - 1;
    d = random.uniform(diameter[b], diameter[b + 1]);
  }
  return out;
}

}  // namespace suffusion::dem
