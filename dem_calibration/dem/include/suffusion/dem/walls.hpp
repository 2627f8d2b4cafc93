#pragma once
// Six rigid frictionless walls of a rectangular box (the "fix wall"), each fixed, moved at an
// imposed velocity (strain control) or servo-controlled to a target stress.
// Index: 0 x-, 1 x+, 2 y-, 3 y+, 4 z-, 5 z+. The axial direction of the triaxial is z.
// Stresses are compression positive.
#include <array>

#include "suffusion/dem/contact_law.hpp"
#include "suffusion/dem/particles.hpp"

namespace suffusion::dem {

enum class WallControl : int { fixed = 0, velocity = 1, stress = 2 };

struct Wall {
  double position = 0.0;
  WallControl control = WallControl::fixed;
  double velocity = 0.0;       // imposed (velocity control) or last servo velocity, along +axis
  double target_stress = 0.0;  // for stress control
  double mean_velocity = 0.0;  // servo: running mean of its velocity, fed forward (removes lag bias)
  // Results of the last force evaluation.
  double force = 0.0;      // compressive normal force the spheres exert on the wall (>= 0)
  double stiffness = 0.0;  // sum of the contact stiffnesses
  int contacts = 0;
};

struct Walls {
  std::array<Wall, 6> wall{};
  // Servo: step = mean_velocity dt + gain (F - F_target) / K_wall, capped; the running mean (weight
  // servo_memory per step) removes the steady lag of a purely proportional servo.
  double servo_gain = 0.5;
  double servo_memory = 0.01;
  double servo_max_strain_rate = 1.0;  // cap on a servo wall's speed, as a strain rate of the box (1/s)

  static int axis_of(int w) { return w / 2; }
  static bool is_upper(int w) { return (w % 2) == 1; }
  double length(int axis) const { return wall[2 * axis + 1].position - wall[2 * axis].position; }
  double area(int axis) const;
  double volume() const { return length(0) * length(1) * length(2); }
  // Mean stress on the two walls normal to `axis`.
  double stress(int axis) const;
  double wall_stress(int w) const { return wall[w].force / area(axis_of(w)); }

  void clear_forces();
  // Adds the wall forces to the particles' force arrays (serial; fixed order) and sums wall forces.
  void apply(const ContactLaw& law, Particles& particles);
  // Moves the walls by one time step (velocity or servo control).
  void move(double time_step);
  void set_all_stress(double target);
};

}  // namespace suffusion::dem
