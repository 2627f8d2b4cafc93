#pragma once
// stability.csv: one row per accepted erosion step (and the state after gravity), with the
// factor of safety of the rows whose state a strength reduction assessed.

#include "suffusion/fe/erosion.hpp"

#include <iomanip>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace suffusion::fe
{
class StabilityTable
{
public:
  void add(const ErosionRecord &record) { rows_.push_back({record, std::nullopt}); }
  double last_fe_max() const { return rows_.back().first.fe_max; }
  /// The factor of safety of the state of the last row.
  void set_factor_of_safety(double fos) { rows_.back().second = fos; }
  std::string text() const
  {
    std::ostringstream out;
    out << "step,t,fe_max,crest_settlement,crest_horizontal,newton_iterations,fos\n" << std::setprecision(10);
    for (std::size_t i = 0; i < rows_.size(); ++i)
    {
      const ErosionRecord &r = rows_[i].first;
      out << i << ',' << r.time << ',' << r.fe_max << ',' << -r.monitor[1] << ',' << r.monitor[0] << ','
          << r.iterations << ',';
      if (rows_[i].second)
        out << *rows_[i].second;
      out << '\n';
    }
    return out.str();
  }

private:
  std::vector<std::pair<ErosionRecord, std::optional<double>>> rows_;
};
}  // namespace suffusion::fe
