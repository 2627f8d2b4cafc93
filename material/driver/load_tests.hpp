#pragma once
// The laboratory tests of suffusion-point, as sequences of controlled steps on one material point.
// Axis 1 (Voigt component 0) is the axial direction; compression positive.

#include "mixed_control.hpp"

#include <string>
#include <vector>

namespace suffusion::material
{
struct LoadTestOptions
{
  double p0 = 100e3;            ///< isotropic stress at the start [Pa]; the card's e0 is the void ratio there
  double axial_strain = 0.25;   ///< end of a triaxial (or oedometer) test
  double eta = 0;               ///< erosion: stress ratio q/p reached before extraction
  double fe_max = 0.05;         ///< erosion: eroded fraction at the end
  double continue_axial_strain = 0;  ///< erosion: drained triaxial of the degraded sample after it
  double failure_strain = 0.20;  ///< erosion: axial strain since extraction began that counts as failure
  int steps = 0;                 ///< steps of the main stage; 0 takes the test's default
  double tolerance = 0;          ///< relative stress error; 0 takes the card's
  /// Budgets for callers that run many tests (the calibration's optimizer, which also tries cards
  /// where the law barely holds): sub-steps per increment (0: the law's default) and material
  /// updates per test (0: none), beyond which the test stops as failed.
  int max_substeps = 0;
  long max_updates = 0;
  std::string path_file;         ///< for test "path"
};

struct LoadRecord
{
  int step = 0;
  std::string stage;
  Vector6 strain = Vector6::Zero();
  Vector6 stress = Vector6::Zero();
  double void_ratio = 0, eroded_fraction = 0, mobilised = 0;
};

struct LoadTestResult
{
  std::vector<LoadRecord> records;
  bool failed = false;           ///< the physical outcome: no equilibrium or runaway strain
  double fe_at_failure = -1;     ///< < 0 when it did not fail during erosion
  std::string failure_reason;
  long updates = 0;
  double wall_seconds = 0;
};

/// Names accepted by run_load_test; anything else is read as a path file.
std::vector<std::string> load_test_names();

/// Runs a named test (or, for any other name, the path file named by it). Throws
/// std::invalid_argument for an unreadable or malformed path file, naming the file, line and column.
LoadTestResult run_load_test(const ChangHicherIntegrator &law, const std::string &test,
                             const LoadTestOptions &options);

/// Stress ratio q/p and the Mohr–Coulomb friction angle of a triaxial-compression stress ratio.
double stress_ratio(const Vector6 &stress);
double friction_angle_deg(double eta);
}  // namespace suffusion::material
