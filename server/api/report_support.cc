#include "server/api/report_support.h"

#include <cmath>
#include <cstdio>

#include "web/figures/display_units.h"

namespace fftune::server {

std::string fmt(double x, const char* f) {
  char b[64];
  std::snprintf(b, sizeof b, f, x);
  return b;
}

std::string length_text(const Json& v, const std::string& unit) {
  if (v.is_number()) return figures::format_with_unit(v.get<double>(), figures::display_unit(std::abs(v.get<double>()), unit));
  if (v.is_null()) return "—";
  std::string out;
  for (const auto& x : v) out += (out.empty() ? "" : ", ") + length_text(x, unit);
  return out;
}

double first_or_value(const Json& v, std::size_t i) { return v.is_number() ? v.get<double>() : v.at(i).get<double>(); }

report::Figure figure(const std::string& base, const std::string& name, int w, int h, const std::string& caption, const std::string& query) {
  return {base + "/plots/" + name + ".png?width=" + std::to_string(w) + "&height=" + std::to_string(h) + query,
          base + "/plots/" + name + ".png?width=" + std::to_string(w * 8 / 5) + "&height=" + std::to_string(h * 8 / 5) + query,
          "",
          caption,
          caption,
          w,
          h};
}

std::string axis_unit(App& app, std::optional<std::int64_t> axis_id) {
  if (!axis_id || !app.repo.get_axis(*axis_id)) return "m";
  return app.axes.get(app.repo, *axis_id, app.limits).model->output_unit;
}

}  // namespace fftune::server
