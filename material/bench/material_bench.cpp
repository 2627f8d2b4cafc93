// Speed against error of the Chang–Hicher integration, on one core.
//
// 1. One plastic increment at η ≈ 0.7: μs per update and stress error against a reference made of
//    20,000 tiny sub-steps, for several tolerances and the three plane rules; plain forward Euler
//    with fixed sub-steps for comparison (the sub-steps it needs for the same error, and the time).
// 2. A whole drained triaxial to 25 %: updates, μs per update, the error of the peak and final η
//    against a reference run with 20× the steps at tolerance 1e-10.
// Timings are medians of several repeats: the machine is shared.

#include "load_tests.hpp"

#include <algorithm>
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
ChangHicherState loaded_state(const ChangHicherLaw &law)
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
    const ChangHicherLaw law(parameters);
    const ChangHicherState start = loaded_state(law);
    ChangHicherState reference = start, next;
    IntegrationOptions fine;
    fine.tolerance = 1e-12;
    for (int k = 0; k < 20000; ++k)
    {
      law.integrate_substepped(reference, increment / 20000, 0.0, next, nullptr, fine);
      reference = next;
    }
    if (rule == "bazant-oh-37")
      reference_37 = reference.stress;
    for (const double tolerance : {1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8})
    {
      IntegrationOptions options;
      options.tolerance = tolerance;
      ChangHicherState end;
      Matrix6 tangent;
      const IntegrationReport report = law.integrate_substepped(start, increment, 0.0, end, &tangent, options);
      const int calls = 2000;
      const double seconds = median_seconds(7, [&] {
        for (int i = 0; i < calls; ++i)
          law.integrate_substepped(start, increment, 0.0, end, &tangent, options);
      });
      std::printf("| %s | %.0e | %d | %d | %.2f | %.2e | %.2e |\n", rule.c_str(), tolerance, report.substeps,
                  report.newton_iterations, 1e6 * seconds / calls, relative_error(end.stress, reference.stress),
                  relative_error(end.stress, reference_37));
    }
    if (rule != "bazant-oh-37")
      continue;
    std::printf("\n### Plain forward Euler (fixed sub-steps, continuum tangent), 2x37\n\n");
    std::printf("| sub-steps | us/update | stress error |\n|---|---|---|\n");
    for (const int substeps : {1, 10, 100, 1000, 10000})
    {
      ChangHicherState end;
      if (law.integrate_forward_euler(start, increment, 0.0, substeps, end).status != IntegrationStatus::ok)
      {
        std::printf("| %d | - | left the admissible set |\n", substeps);
        continue;
      }
      const int calls = std::max(5, 20000 / substeps);
      const double seconds = median_seconds(5, [&] {
        for (int i = 0; i < calls; ++i)
          law.integrate_forward_euler(start, increment, 0.0, substeps, end);
      });
      std::printf("| %d | %.2f | %.2e |\n", substeps, 1e6 * seconds / calls, relative_error(end.stress, reference.stress));
    }
    std::printf("\n");
  }

  std::printf("\n## Whole drained triaxial, 100 kPa to 25 %% axial strain (seed card, 2x37)\n\n");
  const ChangHicherLaw law{ChangHicherParameters{}};
  LoadTestOptions reference_options;
  reference_options.steps = 10000;
  reference_options.tolerance = 1e-10;
  const LoadTestResult reference = run_load_test(law, "drained-triaxial", reference_options);
  auto peak_eta = [](const LoadTestResult &r) {
    double best = 0;
    for (const LoadRecord &record : r.records)
      best = std::max(best, stress_ratio(record.stress));
    return best;
  };
  const double reference_peak = peak_eta(reference);
  const double reference_final = stress_ratio(reference.records.back().stress);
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
                  std::abs(volumetric_strain(result.records.back().strain) - volumetric_strain(reference.records.back().strain)));
    }
  return 0;
}
