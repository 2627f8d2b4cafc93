#pragma once
// A drained triaxial curve read from any CSV that names its columns: the DEM's (suffusion-dem
// triaxial), the point driver's (suffusion-point --test drained-triaxial) or a laboratory file.
#include <optional>
#include <string>
#include <vector>

namespace suffusion::calibration {

struct TriaxialCurve {
  std::string source;  ///< the file, for messages and the report
  /// Compression positive, strains as fractions, Pa; eps_axial strictly increasing.
  std::vector<double> eps_axial, eps_vol, p, q;
  /// σ3 = p − q/3 in triaxial compression, the median over the rows (robust to servo noise).
  double confining = 0;
  /// From the first row where the file has them: `e`, else `porosity` (e = n / (1 − n)).
  std::optional<double> void_ratio;
  bool void_ratio_from_column_e = false;
  std::optional<double> porosity, coordination;
  /// The file's signs were tension positive and were turned to compression positive.
  bool flipped_stress = false, flipped_strain = false;
};

/// Reads the columns eps_axial, eps_vol, p, q (by name, any order, more columns allowed). Rows
/// that repeat the previous axial strain (a final record) are skipped. Throws InputError naming
/// the file and the column for an unreadable file, a missing column, a cell that is not a number,
/// fewer than two points, or an axial strain that decreases.
TriaxialCurve read_triaxial_curve(const std::string& path);

}  // namespace suffusion::calibration
