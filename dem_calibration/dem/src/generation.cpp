#include "suffusion/dem/generation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <unordered_map>
#include <vector>

namespace suffusion::dem {

Scene generate(const GenerationParameters& parameters) {
  if (parameters.count < 2) throw std::invalid_argument("need at least two particles");
  Random random(parameters.seed);
  std::vector<double> diameters = parameters.grading.sample(parameters.count, random);
  std::sort(diameters.begin(), diameters.end(), std::greater<double>());  // large first: easier
  double solid = 0.0;
  for (double d : diameters) solid += 3.14159265358979323846 / 6.0 * d * d * d;
  const double side = std::cbrt(solid / parameters.solid_fraction);
  const double d_max = diameters.front();

  // Placement with a hash grid of cell size d_max.
  const int cells = std::max(1, static_cast<int>(side / d_max));
  const double cell = side / cells;
  std::vector<std::vector<std::uint32_t>> grid(static_cast<std::size_t>(cells) * cells * cells);
  auto cell_index = [&](double x) { return std::min(cells - 1, std::max(0, static_cast<int>(x / cell))); };
  std::vector<Vector3> placed;
  std::vector<double> placed_radius;
  placed.reserve(diameters.size());
  for (std::size_t k = 0; k < diameters.size(); ++k) {
    const double r = 0.5 * diameters[k];
    bool done = false;
    for (int attempt = 0; attempt < 100000 && !done; ++attempt) {
      const Vector3 x(random.uniform(r, side - r), random.uniform(r, side - r), random.uniform(r, side - r));
      const int cx = cell_index(x[0]), cy = cell_index(x[1]), cz = cell_index(x[2]);
      bool overlap = false;
      for (int dz = -1; dz <= 1 && !overlap; ++dz)
        for (int dy = -1; dy <= 1 && !overlap; ++dy)
          for (int dx = -1; dx <= 1 && !overlap; ++dx) {
            const int a = cx + dx, b = cy + dy, c = cz + dz;
            if (a < 0 || b < 0 || c < 0 || a >= cells || b >= cells || c >= cells) continue;
            for (std::uint32_t j : grid[(static_cast<std::size_t>(c) * cells + b) * cells + a]) {
              const double reach = r + placed_radius[j];
              if ((placed[j] - x).squaredNorm() < reach * reach) {
                overlap = true;
                break;
              }
            }
          }
      if (overlap) continue;
      grid[(static_cast<std::size_t>(cz) * cells + cy) * cells + cx].push_back(static_cast<std::uint32_t>(placed.size()));
      placed.push_back(x);
      placed_radius.push_back(r);
      done = true;
    }
    if (!done) throw std::runtime_error("generation: could not place sphere " + std::to_string(k) +
                                        " (lower the initial solid fraction)");
  }
  Scene scene;
  scene.particles.density = parameters.density;
  // Identifiers by increasing position in a fixed order (the insertion order).
  for (std::size_t i = 0; i < placed.size(); ++i)
    scene.particles.add(placed[i], placed_radius[i], static_cast<std::uint32_t>(i));
  for (int a = 0; a < 3; ++a) {
    scene.walls.wall[2 * a].position = 0.0;
    scene.walls.wall[2 * a + 1].position = side;
  }
  scene.update_time_step();
  scene.set_reference();
  return scene;
}

}  // namespace suffusion::dem
