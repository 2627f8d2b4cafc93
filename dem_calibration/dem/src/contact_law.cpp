#include "suffusion/dem/contact_law.hpp"

#include <cmath>

namespace suffusion::dem {

double ContactLaw::friction_coefficient() const {
  return std::tan(friction_deg * 3.14159265358979323846 / 180.0);
}

void evaluate_pair(const ContactLaw& law, double friction_coefficient, const Particles& particles, double time_step,
                   const PairState& pair, PairResult& result) {
  const double* xi = particles.position[pair.first].data();
  const double* xj = particles.position[pair.second].data();
  const double b[3] = {xj[0] - xi[0], xj[1] - xi[1], xj[2] - xi[2]};
  detail::evaluate_pair_at(law, friction_coefficient, particles, time_step, pair, b,
                           (b[0] * b[0] + b[1] * b[1]) + b[2] * b[2], result);
}

}  // namespace suffusion::dem
