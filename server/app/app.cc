#include "server/app/app.h"

#include <cmath>

#include "core/lti/loop_analysis.h"
#include "server/http/problem.h"
#include "server/json/axis_json.h"
#include "server/json/controller_json.h"

namespace fftune::server {

FeedforwardController load_controller(App& app, const storage::ControllerRecord& c) {
  const auto u = c.kind == "ilc_signal" ? app.repo.get_controller_signal(c.id, "u_ff") : std::nullopt;
  return controller_from_record(c, u);
}

Json loop_summary(const AxisModel& model) {
  const LoopAnalysis a = analyze_loop(model.plant, model.feedback, 0.1, 0.0, 4000);
  Json channels = Json::array();
  for (const SisoMargins& m : a.channels) {
    Json gcs = Json::array(), pcs = Json::array();
    for (const auto& g : m.gain_crossovers) gcs.push_back({{"frequency_hz", g.frequency_hz}, {"phase_margin_deg", g.phase_margin_deg}});
    for (const auto& p : m.phase_crossovers) pcs.push_back({{"frequency_hz", p.frequency_hz}, {"gain_margin_db", p.gain_margin_db}});
    channels.push_back({{"crossover_hz", number_or_null(m.crossover_hz())},
                        {"lowest_crossover_hz", number_or_null(m.bandwidth_hz())},
                        {"phase_margin_deg", number_or_null(m.phase_margin_deg())},
                        {"worst_gain_margin_db", number_or_null(m.worst_gain_margin_db())},
                        {"gain_crossovers", gcs},
                        {"phase_crossovers", pcs}});
  }
  return {{"closed_loop_stable", a.closed_loop_stable},
          {"closed_loop_spectral_radius", a.closed_loop_spectral_radius},
          {"peak_sensitivity_db", a.peak_sensitivity_db},
          {"peak_sensitivity_hz", a.peak_sensitivity_hz},
          {"channels", channels},
          {"margins_kind", model.plant.is_siso() ? "siso" : "loop-at-a-time"}};
}

AxisView view_of(storage::AxisRecord record, std::shared_ptr<const AxisModel> model) {
  Json loop = loop_summary(*model);
  return {std::move(record), std::move(model), std::move(loop)};
}

AxisView AxisCache::get(storage::Repository& repo, std::int64_t id, const InputLimits& limits) {
  auto record = repo.get_axis(id);
  if (!record) throw ApiError::not_found("axis " + std::to_string(id) + " does not exist");
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = entries_.find(id);
    if (it != entries_.end() && it->second.updated_at == record->updated_at) return {*record, it->second.model, it->second.loop};
  }
  auto model = std::make_shared<const AxisModel>(axis_model_from_definition(record->name, Json::parse(record->definition_json), limits));
  AxisView view = view_of(std::move(*record), std::move(model));
  put(view);
  return view;
}

void AxisCache::put(const AxisView& view) {
  std::lock_guard<std::mutex> lock(mutex_);
  entries_[view.record.id] = Entry{view.record.updated_at, view.model, view.loop};
}

void AxisCache::forget(std::int64_t id) {
  std::lock_guard<std::mutex> lock(mutex_);
  entries_.erase(id);
}

}  // namespace fftune::server
