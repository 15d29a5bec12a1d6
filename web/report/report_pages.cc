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

std::string page(const std::string& title, const std::string& content, int refresh = 0) {
  mstch::map context{{"title", title}, {"content", content}};
  if (refresh > 0) context.emplace("refresh", std::to_string(refresh));
  return mstch::render(templates::kLayout, context);
}

mstch::array table_json(const std::vector<Table>& tables) {
  mstch::array out;
  for (const Table& t : tables) {
    auto numeric = [&](std::size_t i) { return i < t.numeric.size() && t.numeric[i]; };
    mstch::array headers, rows;
    for (std::size_t i = 0; i < t.headers.size(); ++i) headers.push_back(mstch::map{{"text", t.headers[i]}, {"numeric", numeric(i)}});
    for (const auto& r : t.rows) {
      mstch::array cells;
      for (std::size_t i = 0; i < r.size(); ++i) cells.push_back(mstch::map{{"text", r[i]}, {"numeric", numeric(i)}});
      rows.push_back(mstch::map{{"cells", cells}});
    }
    mstch::map m{{"headers", headers}, {"rows", rows}};
    if (!t.csv_href.empty()) m.emplace("csv_href", t.csv_href);
    out.push_back(m);
  }
  return out;
}

const std::map<std::string, std::string>& partials() {
  static const std::map<std::string, std::string> p{{"trials_table", templates::kTrialsTable},
                                                    {"activity_sections", templates::kActivitySections}};
  return p;
}

}  // namespace

namespace {
mstch::array links(const std::vector<Link>& ls) {
  mstch::array out;
  for (const auto& l : ls) out.push_back(mstch::map{{"text", l.text}, {"href", l.href}});
  return out;
}

mstch::array activity_sections(const std::vector<ActivitySection>& list) {
  mstch::array sections;
  for (const ActivitySection& s : list) {
    mstch::array rows;
    for (const auto& r : s.rows) {
      rows.push_back(mstch::map{{"id", r.id}, {"href", r.href}, {"kind", r.kind}, {"axis", r.axis}, {"axis_href", r.axis_href},
                                {"status", r.status}, {"detail", r.detail}, {"user", r.user}, {"created_at", r.created_at}});
    }
    mstch::map m{{"anchor", s.anchor}, {"heading", s.heading}, {"total", s.total}, {"kind_header", s.kind_header},
                 {"rows", rows}, {"pages", links(s.pages)}, {"empty_text", s.empty_text}};
    if (!s.note.empty()) m.emplace("note", s.note);
    if (!s.more_href.empty()) m.emplace("more_href", s.more_href);
    if (!s.csv_href.empty()) m.emplace("csv_href", s.csv_href);
    sections.push_back(m);
  }
  return sections;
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
  const mstch::array sections = activity_sections(v.sections);
  mstch::array axis_options;
  for (const Option& o : v.filter.axes) axis_options.push_back(mstch::map{{"value", o.value}, {"text", o.text}, {"selected", o.selected}});
  const HistoryFilter& f = v.filter;
  mstch::map context{{"version", v.version},
                     {"storage", v.storage},
                     {"subtitle", v.subtitle},
                     {"filter", mstch::map{{"axis", f.axis}, {"user", f.user}, {"kind", f.kind}, {"status", f.status},
                                           {"from", f.from}, {"to", f.to}, {"axes", axis_options}}},
                     {"filter_active", f.active},
                     {"show_axes", v.show_axes},
                     {"axes", axes},
                     {"axes_total", v.axes_total},
                     {"sections", sections},
                     {"show_trials", v.show_trials},
                     {"trials", trial_rows(v.trials)},
                     {"trials_total", v.trials_total},
                     {"trial_pages", links(v.trial_pages)},
                     {"show_axis", true}};
  if (!f.message.empty()) context.emplace("filter_message", f.message);
  if (!v.trials_note.empty()) context.emplace("trials_note", v.trials_note);
  if (!v.section.empty()) context.emplace("section", v.section);
  if (!v.trials_more_href.empty()) context.emplace("trials_more_href", v.trials_more_href);
  if (!v.trials_csv_href.empty()) context.emplace("trials_csv_href", v.trials_csv_href);
  return page("Tuning history", mstch::render(templates::kIndex, context, partials()));
}

std::string render_axis(const AxisView& v) {
  mstch::array pages;
  for (const auto& l : v.pages) pages.push_back(mstch::map{{"text", l.text}, {"href", l.href}});
  mstch::map context{{"id", v.id},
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
                           {"sections", activity_sections(v.activity)},
                           {"show_axis", false}};
  if (!v.compare_href.empty()) context.emplace("compare_href", v.compare_href);
  if (v.evaluations) {
    const Figure& f = *v.evaluations;
    context.emplace("evaluations", mstch::map{{"src", f.src}, {"large_href", f.large_href}, {"data_href", f.data_href}, {"caption", f.caption},
                                              {"alt", f.alt}, {"width", std::to_string(f.width)}, {"height", std::to_string(f.height)}});
  }
  return page(v.title, mstch::render(templates::kAxis, context, partials()));
}

std::string render_document(const DocumentView& v) {
  mstch::array sections;
  for (const Section& s : v.sections) {
    mstch::array figures;
    for (const Figure& f : s.figures) {
      mstch::map m{{"src", f.src}, {"large_href", f.large_href}, {"caption", f.caption}, {"alt", f.alt},
                   {"width", std::to_string(f.width)}, {"height", std::to_string(f.height)}};
      if (!f.data_href.empty()) m.emplace("data_href", f.data_href);
      figures.push_back(m);
    }
    mstch::map m{{"heading", s.heading}, {"facts", pairs(s.facts)}, {"has_facts", !s.facts.empty()}, {"tables", table_json(s.tables)},
                 {"figures", figures}};
    if (!s.text.empty()) m.emplace("text", s.text);
    sections.push_back(m);
  }
  mstch::array links;
  for (const auto& l : v.links) links.push_back(mstch::map{{"text", l.text}, {"href", l.href}});
  mstch::map context{{"title", v.title}, {"facts", pairs(v.facts)}, {"sections", sections}, {"links", links}, {"has_links", !v.links.empty()}};
  if (!v.subtitle.empty()) context.emplace("subtitle", v.subtitle);
  if (v.refresh_seconds > 0) context.emplace("refresh", std::to_string(v.refresh_seconds));
  return page(v.title, mstch::render(templates::kDocument, context), v.refresh_seconds);
}

std::string render_message(const std::string& title, const std::string& message) {
  return page(title, mstch::render(templates::kMessage, mstch::map{{"title", title}, {"message", message}}));
}

std::string render_login(const std::string& next, const std::string& message) {
  mstch::map context{{"next", next}};
  if (!message.empty()) context.emplace("message", message);
  return page("Log in", mstch::render(templates::kLogin, context));
}

}  // namespace fftune::report
