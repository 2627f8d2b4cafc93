#include "suffusion/dem/walls.hpp"

#include <algorithm>
#include <cmath>

namespace suffusion::dem {

double Walls::area(int axis) const {
  const int a = (axis + 1) % 3, b = (axis + 2) % 3;
  return length(a) * length(b);
}

double Walls::stress(int axis) const {
  return 0.5 * (wall[2 * axis].force + wall[2 * axis + 1].force) / area(axis);
}

void Walls::clear_forces() {
  for (Wall& w : wall) {
    w.force = 0.0;
    w.stiffness = 0.0;
    w.contacts = 0;
  }
}

void Walls::apply(const ContactLaw& law, Particles& particles) {
  clear_forces();
  const std::size_t n = particles.size();
  for (std::size_t i = 0; i < n; ++i) {
    const double r = particles.radius[i];
    const Vector3& x = particles.position[i];
    for (int a = 0; a < 3; ++a) {
      const double lower_overlap = r - (x[a] - wall[2 * a].position);
      const double upper_overlap = r - (wall[2 * a + 1].position - x[a]);
      if (lower_overlap > 0.0) {
        const double k = law.wall_stiffness(r);
        const double f = k * lower_overlap;
        particles.force[i][a] += f;
        Wall& w = wall[2 * a];
        w.force += f;
        w.stiffness += k;
        ++w.contacts;
      }
      if (upper_overlap > 0.0) {
        const double k = law.wall_stiffness(r);
        const double f = k * upper_overlap;
        particles.force[i][a] -= f;
        Wall& w = wall[2 * a + 1];
        w.force += f;
        w.stiffness += k;
        ++w.contacts;
      }
    }
  }
}

void Walls::move(double time_step) {
  for (int w = 0; w < 6; ++w) {
    Wall& wl = wall[w];
    const int axis = axis_of(w);
    if (wl.control == WallControl::fixed) {
      wl.velocity = 0.0;
      continue;
    }
    if (wl.control == WallControl::stress) {
      const double a = area(axis);
      const double excess = wl.force - wl.target_stress * a;  // > 0: too much compression, back off
      const double max_step = servo_max_strain_rate * length(axis) * time_step;
      double step = wl.stiffness > 0.0 ? servo_gain * excess / wl.stiffness : (excess > 0 ? max_step : -max_step);
      // Outward is -axis for the lower wall, +axis for the upper wall.
      step = is_upper(w) ? step : -step;
      step = std::clamp(step + wl.mean_velocity * time_step, -max_step, max_step);
      wl.velocity = step / time_step;
      wl.mean_velocity += servo_memory * (wl.velocity - wl.mean_velocity);
    }
    wl.position += wl.velocity * time_step;
  }
}

void Walls::set_all_stress(double target) {
  for (Wall& w : wall) {
    w.control = WallControl::stress;
    w.target_stress = target;
    w.mean_velocity = 0.0;
  }
}

}  // namespace suffusion::dem
