#include "web/figures/display_units.h"

#include <cmath>
#include <cstdio>

namespace fftune::figures {

DisplayUnit display_unit(double max_abs, const std::string& si_unit) {
  if (!(max_abs > 0.0) || !std::isfinite(max_abs)) return {1.0, si_unit};
  struct Prefix {
    double scale;
    const char* prefix;
  };
  static const Prefix prefixes[] = {{1e-3, "k"}, {1.0, ""}, {1e3, "m"}, {1e6, "µ"}, {1e9, "n"}, {1e12, "p"}};
  // Largest scale that keeps max_abs·scale ≥ 0.5 … pick the prefix where the value is in [1, 1000).
  for (const Prefix& p : prefixes) {
    const double v = max_abs * p.scale;
    if (v >= 0.999 && v < 999.5) return {p.scale, std::string(p.prefix) + si_unit};
  }
  return max_abs >= 1000.0 ? DisplayUnit{1e-3, "k" + si_unit} : DisplayUnit{1e12, "p" + si_unit};
}

std::string format_with_unit(double value, const DisplayUnit& unit) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3g %s", value * unit.scale, unit.unit.c_str());
  return buf;
}

}  // namespace fftune::figures
