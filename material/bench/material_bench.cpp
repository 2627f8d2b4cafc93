// Speed against error of the Chang–Hicher integration, on one core.
//
// 1. One plastic increment at η ≈ 0.7: μs per update and stress error against a reference made of
//    20,000 tiny sub-steps, for several tolerances and the three plane rules; plain forward Euler
//    with fixed sub-steps for comparison (the sub-steps it needs for the same error, and the time).
// 2. A whole drained triaxial to 25 %: updates, μs per update, the error of the peak and final η
//    against a reference run with 20× the steps at tolerance 1e-10.
// Timings are medians of several repeats: the machine is shared.

#include "forward_euler.hpp"
#include "load_tests.hpp"

#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <vector>

using namespace suffusion::material;

namespace
{
double seconds_since(std::chrono::steady_clock::time_point start)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

template <class Work>
double median_seconds(int repeats, Work work)
{
  std::vector<double> times;
  for (int i = 0; i < repeats; ++i)
  {
    const auto start = std::chrono::steady_clock::now();
    work();
    times.push_back(seconds_since(start));
  }
  std::sort(times.begin(), times.end());
  return times[times.size() / 2];
}

/// A state loaded to η = 0.7 at 100 kPa, as in the erosion test.
ChangHicherPointState loaded_state(const ChangHicherIntegrator &law)
{
  MaterialPoint point(law, law.initial_state((Vector6() << 1e5, 1e5, 1e5, 0, 0, 0).finished(), law.parameters().e0));
  const double axial = 1e5 * (3 + 2 * 0.7) / (3 - 0.7);
  for (int i = 1; i <= 50; ++i)
  {
    ControlledStep step;
    step.stress_controlled = {true, true, true, false, false, false};
    step.stress_end << 1e5 + (axial - 1e5) * i / 50, 1e5, 1e5, 0, 0, 0;
    point.apply(step);
  }
  return point.state();
}

double relative_error(const Vector6 &a, const Vector6 &reference)
{
  return (a - reference).norm() / reference.norm();
}

/// The reference end state of an increment: 20,000 tiny sub-steps at tolerance 1e-12.
ChangHicherPointState reference_end(const ChangHicherIntegrator &law, const ChangHicherPointState &start, const Vector6 &increment)
{
  ChangHicherPointState reference = start, next;
  IntegrationOptions fine;
  fine.tolerance = 1e-12;
  for (int k = 0; k < 20000; ++k)
  {
    law.integrate_substepped(reference, increment / 20000, 0.0, next, nullptr, fine);
    reference = next;
  }
  return reference;
}

/// One row of a speed/error table: sub-steps, Newton iterations, μs per update (median of 7
/// repeats of 2,000 calls, tangent requested) and the stress error against `reference`.
void print_update_row(const char *label, const ChangHicherIntegrator &law, const ChangHicherPointState &start,
                      const Vector6 &increment, double tolerance, const Vector6 &reference, const Vector6 *reference_37)
{
  IntegrationOptions options;
  options.tolerance = tolerance;
  ChangHicherPointState end;
  Matrix6 tangent;
  const IntegrationReport report = law.integrate_substepped(start, increment, 0.0, end, &tangent, options);
  if (report.status != IntegrationStatus::ok)
  {
    std::printf("| %s | %.0e | - | - | - | no equilibrium | |\n", label, tolerance);
    return;
  }
  const int calls = 2000;
  const double seconds = median_seconds(7, [&] {
    for (int i = 0; i < calls; ++i)
      law.integrate_substepped(start, increment, 0.0, end, &tangent, options);
  });
  std::printf("| %s | %.0e | %d | %d | %.2f | %.2e |", label, tolerance, report.substeps, report.newton_iterations,
              1e6 * seconds / calls, relative_error(end.stress, reference));
  if (reference_37)
    std::printf(" %.2e |", relative_error(end.stress, *reference_37));
  std::printf("\n");
}
}  // namespace

int main()
{
  const Vector6 increment = (Vector6() << 1e-4, -2e-5, -3e-5, 1e-5, 0, 0).finished();
  std::printf("# Chang-Hicher integration: speed against error (one core)\n\n");
  std::printf("## One plastic increment at eta = 0.7 (d_eps = 1e-4 axial, mixed lateral and shear)\n\n");
  std::printf("| rule | tolerance | sub-steps | Newton its | us/update | stress error | diff. to 2x37 |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  Vector6 reference_37;
  for (const std::string rule : {"bazant-oh-37", "bazant-oh-33", "bazant-oh-21"})
  {
    ChangHicherParameters parameters;
    parameters.planes = rule;
    const ChangHicherIntegrator law(parameters);
    const ChangHicherPointState start = loaded_state(law);
    const ChangHicherPointState reference = reference_end(law, start, increment);
    if (rule == "bazant-oh-37")
      reference_37 = reference.stress;
    for (const double tolerance : {1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8})
      print_update_row(rule.c_str(), law, start, increment, tolerance, reference.stress, &reference_37);
  }

  // The rest on the default rule, 2x37.
  const ChangHicherIntegrator law{ChangHicherParameters{}};
  const ChangHicherPointState start = loaded_state(law);
  const ChangHicherPointState reference = reference_end(law, start, increment);
  std::printf("\n### Plain forward Euler (fixed sub-steps, continuum tangent), 2x37\n\n");
  std::printf("| sub-steps | us/update | stress error |\n|---|---|---|\n");
  for (const int substeps : {1, 10, 100, 1000, 10000})
  {
    ChangHicherPointState end;
    if (integrate_forward_euler(law, start, increment, 0.0, substeps, end).status != IntegrationStatus::ok)
    {
      std::printf("| %d | - | left the admissible set |\n", substeps);
      continue;
    }
    const int calls = std::max(5, 20000 / substeps);
    const double seconds = median_seconds(5, [&] {
      for (int i = 0; i < calls; ++i)
        integrate_forward_euler(law, start, increment, 0.0, substeps, end);
    });
    std::printf("| %d | %.2f | %.2e |\n", substeps, 1e6 * seconds / calls, relative_error(end.stress, reference.stress));
  }
  std::printf("\n");

  // The increment's size sets how far one Newton solve reaches: the scheme is second order, so
  // the error of one step falls as its cube and the Newton iterations fall with it.
  std::printf("### Increment size (same direction, 2x37, tolerance 1e-6)\n\n");
  std::printf("| axial increment | tolerance | sub-steps | Newton its | us/update | stress error |\n");
  std::printf("|---|---|---|---|---|---|\n");
  for (const double scale : {1e-2, 1e-1, 0.15, 0.2, 0.3, 1.0, 3.0})
  {
    const Vector6 scaled = scale * increment;
    char label[32];
    std::snprintf(label, sizeof label, "%.1e", scaled[0]);
    print_update_row(label, law, start, scaled, 1e-6, reference_end(law, start, scaled).stress, nullptr);
  }
  std::printf("\n");

  // Hertz–Mindlin contacts (the card option), with k_n and k_p at 100 kPa equal to the seed's.
  {
    std::printf("### Contact elasticity (2x37, the same increment)\n\n");
    std::printf("| contacts | tolerance | sub-steps | Newton its | us/update | stress error |\n");
    std::printf("|---|---|---|---|---|---|\n");
    ChangHicherParameters hertz;
    hertz.contact_elasticity = "hertz-mindlin";
    hertz.grain_shear_modulus = 29e9;
    const double l = hertz.branch_length, force_at_100kpa = 3 * 100e3 * l * l / hertz.contact_density;
    hertz.kn_over_d = 250e6 / std::pow(force_at_100kpa / (hertz.grain_shear_modulus * l * l), hertz.hertz_exponent);
    hertz.kp_over_kn = 250e6 / hertz.kn_over_d;
    for (const ChangHicherParameters &parameters : {ChangHicherParameters{}, hertz})
    {
      const ChangHicherIntegrator contact_law(parameters);
      const ChangHicherPointState contact_start = loaded_state(contact_law);
      const Vector6 contact_reference = reference_end(contact_law, contact_start, increment).stress;
      for (const double tolerance : {1e-4, 1e-6})
        print_update_row(parameters.contact_elasticity.c_str(), contact_law, contact_start, increment, tolerance,
                         contact_reference, nullptr);
    }
    std::printf("\n");
  }

  std::printf("\n## Whole drained triaxial, 100 kPa to 25 %% axial strain (seed card, 2x37)\n\n");
  LoadTestOptions reference_options;
  reference_options.steps = 10000;
  reference_options.tolerance = 1e-10;
  const LoadTestResult reference_run = run_load_test(law, "drained-triaxial", reference_options);
  auto peak_eta = [](const LoadTestResult &r) {
    double best = 0;
    for (const LoadRecord &record : r.records)
      best = std::max(best, stress_ratio(record.stress));
    return best;
  };
  const double reference_peak = peak_eta(reference_run);
  const double reference_final = stress_ratio(reference_run.records.back().stress);
  std::printf("| steps | tolerance | updates | wall s | us/update | peak eta error | final eta error | eps_v error |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (const int steps : {100, 500, 2000})
    for (const double tolerance : {1e-4, 1e-6, 1e-8})
    {
      LoadTestOptions options;
      options.steps = steps;
      options.tolerance = tolerance;
      LoadTestResult result;
      const double seconds = median_seconds(3, [&] { result = run_load_test(law, "drained-triaxial", options); });
      std::printf("| %d | %.0e | %ld | %.3f | %.2f | %.2e | %.2e | %.2e |\n", steps, tolerance, result.updates, seconds,
                  1e6 * seconds / result.updates, std::abs(peak_eta(result) - reference_peak) / reference_peak,
                  std::abs(stress_ratio(result.records.back().stress) - reference_final) / reference_final,
                  std::abs(volumetric_strain(result.records.back().strain) - volumetric_strain(reference_run.records.back().strain)));
    }
  return 0;
}
