#include "web/report/report_pages.h"

#include <mstch/mstch.hpp>

#include "web/report/templates.h"

namespace fftune::report {
namespace {

mstch::array trial_rows(const std::vector<TrialRow>& rows) {
  mstch::array out;
  for (const auto& t : rows) {
    out.push_back(mstch::map{{"id", t.id},
                             {"axis", t.axis},
                             {"axis_href", t.axis_href},
                             {"reference", t.reference},
                             {"source", t.source},
                             {"length", t.length},
                             {"rms", t.rms},
                             {"max", t.max},
                             {"created_at", t.created_at},
                             {"plot_href", t.plot_href},
                             {"plot_large_href", t.plot_large_href},
                             {"csv_href", t.csv_href},
                             {"json_href", t.json_href}});
  }
  return out;
}

mstch::array pairs(const std::vector<KeyValue>& kv) {
  mstch::array out;
  for (const auto& p : kv) out.push_back(mstch::map{{"key", p.key}, {"value", p.value}});
  return out;
}

std::string page(const std::string& title, const std::string& content) {
  return mstch::render(templates::kLayout, mstch::map{{"title", title}, {"content", content}});
}

const std::map<std::string, std::string>& partials() {
  static const std::map<std::string, std::string> p{{"trials_table", templates::kTrialsTable}};
  return p;
}

}  // namespace

std::string render_index(const IndexView& v) {
  mstch::array axes;
  for (const auto& a : v.axes) {
    axes.push_back(mstch::map{{"id", a.id},
                              {"name", a.name},
                              {"preset", a.preset},
                              {"sample_time", a.sample_time},
                              {"channels", a.channels},
                              {"structure", a.structure},
                              {"crossover", a.crossover},
                              {"created_at", a.created_at},
                              {"href", a.href}});
  }
  const mstch::map context{{"version", v.version},   {"storage", v.storage},           {"axes", axes},
                           {"axes_total", v.axes_total}, {"trials", trial_rows(v.trials)}, {"trials_total", v.trials_total},
                           {"show_axis", true}};
  return page("Tuning history", mstch::render(templates::kIndex, context, partials()));
}

std::string render_axis(const AxisView& v) {
  mstch::array pages;
  for (const auto& l : v.pages) pages.push_back(mstch::map{{"text", l.text}, {"href", l.href}});
  const mstch::map context{{"id", v.id},
                           {"name", v.name},
                           {"title", v.title},
                           {"facts", pairs(v.facts)},
                           {"description", v.description},
                           {"models", pairs(v.models)},
                           {"loop", pairs(v.loop)},
                           {"bode_href", v.bode_href},
                           {"bode_large_href", v.bode_large_href},
                           {"trials", trial_rows(v.trials)},
                           {"trials_total", v.trials_total},
                           {"pages", pages},
                           {"show_axis", false}};
  return page(v.title, mstch::render(templates::kAxis, context, partials()));
}

std::string render_message(const std::string& title, const std::string& message) {
  return page(title, mstch::render(templates::kMessage, mstch::map{{"title", title}, {"message", message}}));
}

}  // namespace fftune::report
