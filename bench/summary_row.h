#pragma once
/// @file
/// One row of the table `./fftune.sh bench` prints at its end (bench/summary.py): each figure
/// with fftune's time, the comparison's time and their ratio, all from the same run. A driver
/// appends its rows as JSON lines to the file named by FFTUNE_BENCH_ROWS; without it, nothing is
/// written (the driver's own tables are still printed). bench/summary_row.py is the same for the
/// Python drivers.

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace fftune::bench {

/// `comparison` names what fftune is compared with: an oracle or peer, run in the same process
/// or a child (`comparison_s` its time), or a target ("target" with the bound as
/// `comparison_s`). `agreement` says whether the results agree (and to what tolerance) or
/// whether the target is met. comparison_s = NaN: the comparison did not run (say why in
/// `agreement`).
inline void summary_row(const std::string& figure, double fftune_s, const std::string& comparison, double comparison_s,
                        const std::string& agreement) {
  const char* path = std::getenv("FFTUNE_BENCH_ROWS");
  if (path == nullptr || *path == '\0') return;
  nlohmann::json row = {{"figure", figure}, {"fftune_s", fftune_s}, {"comparison", comparison}, {"agreement", agreement}};
  row["comparison_s"] = std::isfinite(comparison_s) ? nlohmann::json(comparison_s) : nlohmann::json(nullptr);
  std::ofstream(path, std::ios::app) << row.dump() << "\n";
}

}  // namespace fftune::bench
