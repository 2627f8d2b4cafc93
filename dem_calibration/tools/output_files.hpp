#pragma once
// Output files of suffusion-dem: written to PATH.partial and renamed when complete, never with NaN.
#include <cmath>
#include <iomanip>
#include <stdexcept>
#include <string>

#include "suffusion/dem/measures.hpp"
#include "suffusion/tools/atomic_file.hpp"

namespace suffusion::dem::tools {

inline double finite(double x, const char* what) {
  if (!std::isfinite(x)) throw std::runtime_error(std::string("non-finite value of ") + what + " (not written)");
  return x;
}

// The time series, contract columns first.
class TimeSeries {
 public:
  explicit TimeSeries(const std::string& path) : file_(path) {
    file_.stream() << "step,time,eps_axial,eps_vol,p,q,eta,porosity,coordination,fe,unbalanced,"
                      "sigma_1,sigma_2,sigma_3,eps_1,eps_2,eps_3,love_weber_p,love_weber_q,"
                      "love_weber_11,love_weber_22,love_weber_33,mechanical_coordination,"
                      "kinetic_energy,n_particles,stage\n";
    file_.stream() << std::setprecision(10);
  }
  void row(std::uint64_t step, double time, const Measures& m, const std::string& stage) {
    auto& o = file_.stream();
    const double values[] = {time, m.strain[2], m.volumetric_strain, m.p, m.q, m.eta, m.porosity,
                             m.coordination, m.fe, m.unbalanced, m.wall_stress[2], m.wall_stress[0],
                             m.wall_stress[1], m.strain[2], m.strain[0], m.strain[1], m.love_weber_p,
                             m.love_weber_q, m.love_weber(2, 2), m.love_weber(0, 0), m.love_weber(1, 1),
                             m.mechanical_coordination, m.kinetic_energy};
    o << step;
    for (double v : values) o << ',' << finite(v, "a CSV column");
    o << ',' << m.particle_count << ',' << stage << '\n';
    ++rows_;
  }
  void commit() { file_.commit(); }
  std::size_t rows() const { return rows_; }

 private:
  suffusion::tools::AtomicFile file_;
  std::size_t rows_ = 0;
};

}  // namespace suffusion::dem::tools
