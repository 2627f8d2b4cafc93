#include "suffusion/material/voigt.hpp"

#include <cmath>

namespace suffusion::material
{
double deviatoric_stress(const Vector6 &s)
{
  const double j2 = ((s[0] - s[1]) * (s[0] - s[1]) + (s[1] - s[2]) * (s[1] - s[2]) +
                     (s[2] - s[0]) * (s[2] - s[0])) / 6.0 +
                    s[3] * s[3] + s[4] * s[4] + s[5] * s[5];
  return std::sqrt(3.0 * j2);
}

Matrix3 stress_tensor(const Vector6 &s)
{
  Matrix3 t;
  t << s[0], s[3], s[4], s[3], s[1], s[5], s[4], s[5], s[2];
  return t;
}

Vector6 stress_voigt(const Matrix3 &t)
{
  Vector6 s;
  s << t(0, 0), t(1, 1), t(2, 2), t(0, 1), t(0, 2), t(1, 2);
  return s;
}

Matrix3 strain_tensor(const Vector6 &e)
{
  Matrix3 t;
  t << e[0], 0.5 * e[3], 0.5 * e[4], 0.5 * e[3], e[1], 0.5 * e[5], 0.5 * e[4], 0.5 * e[5], e[2];
  return t;
}

Vector6 strain_voigt(const Matrix3 &t)
{
  Vector6 e;
  e << t(0, 0), t(1, 1), t(2, 2), 2.0 * t(0, 1), 2.0 * t(0, 2), 2.0 * t(1, 2);
  return e;
}
}  // namespace suffusion::material
