#pragma once
// What a material update reports instead of throwing (the MFront/MGIS convention): a status and,
// when the step was too large, by how much the caller should shrink it.

namespace suffusion::material
{
enum class IntegrationStatus
{
  ok,                  ///< converged within the tolerance; the end state and tangent are valid
  needs_smaller_step,  ///< retry with the increment scaled by suggested_step_factor
  failed               ///< no admissible state exists for this increment (e.g. no equilibrium)
};

struct IntegrationReport
{
  IntegrationStatus status = IntegrationStatus::ok;
  double suggested_step_factor = 1.0;  ///< in (0, 1] when status is needs_smaller_step
  int newton_iterations = 0;           ///< summed over sub-steps
  int substeps = 1;                    ///< accepted sub-steps
  double error_estimate = 0.0;         ///< relative stress error of the last accepted (sub-)step
  bool tension_cutoff = false;         ///< the point opened: the increment asked for tension
};

inline const char *to_string(IntegrationStatus status)
{
  switch (status)
  {
    case IntegrationStatus::ok: return "ok";
    case IntegrationStatus::needs_smaller_step: return "needs_smaller_step";
    case IntegrationStatus::failed: return "failed";
  }
  return "unknown";
}
}  // namespace suffusion::material
