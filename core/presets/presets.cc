#include "core/presets/presets.h"

#include "core/common/error.h"

namespace fftune {

std::vector<std::string> preset_names() { return {"dai-double-mass", "feng-piezo", "boeren-two-mass", "bristow-pkm"}; }

AxisModel make_preset(std::string_view name) {
  if (name == "dai-double-mass") return dai_double_mass();
  if (name == "feng-piezo") return feng_piezo();
  if (name == "boeren-two-mass") return boeren_two_mass();
  if (name == "bristow-pkm") return bristow_pkm();
  std::string known;
  for (const auto& n : preset_names()) known += (known.empty() ? "" : ", ") + n;
  throw InvalidArgument("preset", "unknown preset '" + std::string(name) + "'; known presets: " + known);
}

}  // namespace fftune
