// /reports: the lab's tuning history. Every list (ILC sessions, tuning sessions, jobs,
// controllers, trials) is filterable by axis, user, kind, status and a date range (UTC days),
// newest first; ?section= shows one list, paginated. A malformed filter gets the page back with
// a message naming the field (400), never a 500. Data gathered here; markup in web/report.
#include <charconv>
#include <chrono>
#include <cstdio>
#include <map>

#include "server/api/api.h"
#include "server/api/report_support.h"

namespace fftune::server {
namespace {

constexpr int kOverviewRows = 10;
constexpr int kPageRows = 25;
constexpr int kCsvRows = 1000;  ///< a list's CSV download: its newest 1000 rows
constexpr std::size_t kMaxFilterText = 100;

/// What is wrong with the filter, in words for the page.
struct BadFilter {
  std::string message;
};

struct Filters {
  std::optional<std::int64_t> axis;
  std::optional<std::string> user, kind, status, from, to;  ///< as given (from/to: YYYY-MM-DD)
  storage::StampFilter stamp;                               ///< user and the range as stamp bounds
  std::string section;                                      ///< "" = overview
  int page = 1;
  bool any() const { return axis || user || kind || status || from || to; }
};

const std::vector<std::pair<std::string, std::string>>& section_names() {
  static const std::vector<std::pair<std::string, std::string>> names{
      {"ilc-sessions", "ILC sessions"}, {"tuning-sessions", "Tuning sessions"}, {"jobs", "Jobs"}, {"controllers", "Controllers"}, {"trials", "Trials"}};
  return names;
}

std::optional<std::string> text_param(const Request& req, const std::string& name) {
  auto v = req.query_value(name);
  if (!v || v->empty()) return std::nullopt;
  if (v->size() > kMaxFilterText) throw BadFilter{"The " + name + " filter is longer than " + std::to_string(kMaxFilterText) + " characters."};
  return v;
}

/// "YYYY-MM-DD" → the stamp of that day's midnight UTC plus `add_days` days.
std::string day_stamp(const std::string& field, const std::string& text, int add_days) {
  const auto bad = [&] { return BadFilter{"The '" + field + "' date must be a calendar day as YYYY-MM-DD; got '" + text + "'."}; };
  if (text.size() != 10 || text[4] != '-' || text[7] != '-') throw bad();
  auto number = [&](std::size_t at, std::size_t len) {
    int v = 0;
    const auto [end, ec] = std::from_chars(text.data() + at, text.data() + at + len, v);
    if (ec != std::errc() || end != text.data() + at + len) throw bad();
    return v;
  };
  using namespace std::chrono;
  const year_month_day ymd{year{number(0, 4)}, month{static_cast<unsigned>(number(5, 2))}, day{static_cast<unsigned>(number(8, 2))}};
  if (!ymd.ok()) throw bad();
  const year_month_day out{sys_days{ymd} + days{add_days}};
  char b[40];
  std::snprintf(b, sizeof b, "%04d-%02u-%02uT00:00:00.000Z", static_cast<int>(out.year()), static_cast<unsigned>(out.month()),
                static_cast<unsigned>(out.day()));
  return b;
}

int positive_int(const std::string& field, const std::string& text) {
  int v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || v < 1) {
    throw BadFilter{"The " + field + " must be a positive integer; got '" + text + "'."};
  }
  return v;
}

Filters parse_filters(App& app, const Request& req) {
  Filters f;
  if (auto a = text_param(req, "axis")) {
    f.axis = positive_int("axis", *a);
    if (!app.repo.get_axis(*f.axis)) throw BadFilter{"There is no axis " + *a + "."};
  }
  f.user = text_param(req, "user");
  f.kind = text_param(req, "kind");
  f.status = text_param(req, "status");
  f.from = text_param(req, "from");
  f.to = text_param(req, "to");
  f.stamp.created_by = f.user;
  if (f.from) f.stamp.created_from = day_stamp("from", *f.from, 0);
  if (f.to) f.stamp.created_before = day_stamp("to", *f.to, 1);  // the 'to' day is included
  if (f.from && f.to && *f.stamp.created_from >= *f.stamp.created_before) {
    throw BadFilter{"The date range is empty: 'from' (" + *f.from + ") is after 'to' (" + *f.to + ")."};
  }
  if (auto s = text_param(req, "section")) {
    bool known = false;
    std::string names;
    for (const auto& [id, heading] : section_names()) {
      known = known || id == *s;
      names += (names.empty() ? "" : ", ") + id;
    }
    if (!known) throw BadFilter{"Unknown section '" + *s + "'; the sections are " + names + "."};
    f.section = *s;
  }
  if (auto p = text_param(req, "page")) f.page = positive_int("page number", *p);
  return f;
}

/// /reports with the filters (and optionally a section and page).
std::string history_href(const Filters& f, const std::string& section, int page = 1) {
  std::string q;
  auto add = [&](const char* name, const std::optional<std::string>& v) {
    if (v) q += (q.empty() ? "?" : "&") + std::string(name) + "=" + url_escape(*v);
  };
  add("axis", f.axis ? std::optional<std::string>(std::to_string(*f.axis)) : std::nullopt);
  add("user", f.user);
  add("kind", f.kind);
  add("status", f.status);
  add("from", f.from);
  add("to", f.to);
  if (!section.empty()) add("section", section);
  if (page > 1) add("page", std::to_string(page));
  return "/reports" + q;
}

class AxisNames {
 public:
  explicit AxisNames(App& app) : app_(app) {}
  const std::pair<std::string, std::string>& operator()(std::int64_t id) {  // name, output unit
    auto it = info_.find(id);
    if (it == info_.end()) {
      const auto a = app_.repo.get_axis(id);
      it = info_.emplace(id, std::make_pair(a ? a->name : "#" + std::to_string(id), axis_unit(app_, id))).first;
    }
    return it->second;
  }

 private:
  App& app_;
  std::map<std::int64_t, std::pair<std::string, std::string>> info_;
};

/// Fills a section's rows, total, pagination and "all" link from one page of records.
template <typename Record, typename ToRow>
void fill_section(report::ActivitySection& s, const Filters& f, const storage::Page<Record>& page, int limit, ToRow to_row) {
  for (const auto& r : page.items) s.rows.push_back(to_row(r));
  s.total = std::to_string(page.total);
  if (f.section.empty()) {
    if (page.total > static_cast<std::int64_t>(page.items.size())) s.more_href = history_href(f, s.anchor) + "#" + s.anchor;
    return;
  }
  const std::int64_t pages = (page.total + limit - 1) / limit;
  if (pages <= 1) return;
  const std::int64_t first = std::max<std::int64_t>(1, f.page - 10), last = std::min<std::int64_t>(pages, f.page + 10);
  if (first > 1) s.pages.push_back({"1 …", history_href(f, s.anchor, 1)});
  for (std::int64_t p = first; p <= last; ++p) {
    s.pages.push_back({p == f.page ? "[" + std::to_string(p) + "]" : std::to_string(p), history_href(f, s.anchor, static_cast<int>(p))});
  }
  if (last < pages) s.pages.push_back({"… " + std::to_string(pages), history_href(f, s.anchor, static_cast<int>(pages))});
}

std::string filter_summary(const Filters& f, AxisNames& axes) {
  std::string out;
  auto add = [&](const std::string& s) { out += (out.empty() ? "" : ", ") + s; };
  if (f.axis) add("axis " + axes(*f.axis).first);
  if (f.user) add("user " + *f.user);
  if (f.kind) add("kind " + *f.kind);
  if (f.status) add("status " + *f.status);
  if (f.from) add("from " + *f.from);
  if (f.to) add("to " + *f.to + " (UTC days)");
  return out;
}

void add_axis_options(App& app, report::HistoryFilter& form, std::optional<std::int64_t> selected) {
  storage::AxisQuery aq;
  aq.limit = 200;
  form.axes.push_back({"", "all axes", !selected});
  for (const auto& a : app.repo.list_axes(aq).items) {
    form.axes.push_back({std::to_string(a.id), a.name + " (#" + std::to_string(a.id) + ")", selected && *selected == a.id});
  }
}

report::HistoryFilter form_as_given(const Request& req) {
  report::HistoryFilter form;
  auto echo = [&](const char* name) { return req.query_value(name).value_or("").substr(0, kMaxFilterText); };
  form.axis = echo("axis");
  form.user = echo("user");
  form.kind = echo("kind");
  form.status = echo("status");
  form.from = echo("from");
  form.to = echo("to");
  form.active = !(form.axis + form.user + form.kind + form.status + form.from + form.to).empty();
  return form;
}

/// A list query of the filter's axis and stamp bounds, `limit` rows from `offset` (each list adds
/// the fields it has: status, kind).
template <typename Query>
Query list_query(const Filters& f, int limit, int offset) {
  Query q;
  q.axis_id = f.axis;
  q.stamp = f.stamp;
  q.limit = limit;
  q.offset = offset;
  return q;
}

/// The lists other than trials (ILC sessions, tuning sessions, jobs, controllers) under the
/// filter: all of them in the overview, else the one section; `limit` rows from `offset`.
std::vector<report::ActivitySection> activity_sections(App& app, const Filters& f, int limit, int offset, AxisNames& axes) {
  std::vector<report::ActivitySection> out;
  auto shown = [&](const std::string& id) { return f.section.empty() || f.section == id; };
  auto axis_href = [](std::int64_t id) { return "/reports/axes/" + std::to_string(id); };
  auto not_applicable = [&](report::ActivitySection& s, const char* field, const std::optional<std::string>& value) {
    if (value && s.note.empty()) {
      s.note = s.heading + " have no " + field + "; not listed while filtering by " + field + ".";
      s.total = "—";
    }
  };
  auto section = [&](const std::string& id, const std::string& kind_header) {
    report::ActivitySection s;
    s.anchor = id;
    for (const auto& [sid, heading] : section_names())
      if (sid == id) s.heading = heading;
    s.kind_header = kind_header;
    s.empty_text = f.any() ? "None match the filter." : "None yet.";
    return s;
  };

  if (shown("ilc-sessions")) {
    report::ActivitySection s = section("ilc-sessions", "algorithm (stage)");
    auto q = list_query<storage::IlcSessionQuery>(f, limit, offset);
    q.status = f.status;
    q.algorithm = f.kind;
    fill_section(s, f, app.repo.list_ilc_sessions(q), limit, [&](const storage::IlcSessionRecord& r) {
      return report::ActivityRow{std::to_string(r.id), "/reports/ilc-sessions/" + std::to_string(r.id), r.algorithm + " (" + r.stage + ")",
                                 axes(r.axis_id).first, axis_href(r.axis_id), r.status, std::to_string(r.iteration) + " iterations",
                                 r.stamp.created_by, r.stamp.created_at};
    });
    out.push_back(std::move(s));
  }
  if (shown("tuning-sessions")) {
    report::ActivitySection s = section("tuning-sessions", "method (stage)");
    auto q = list_query<storage::TuningSessionQuery>(f, limit, offset);
    q.status = f.status;
    q.method = f.kind;
    fill_section(s, f, app.repo.list_tuning_sessions(q), limit, [&](const storage::TuningSessionRecord& r) {
      return report::ActivityRow{std::to_string(r.id), "/reports/tuning-sessions/" + std::to_string(r.id), r.method + " (" + r.stage + ")",
                                 axes(r.axis_id).first, axis_href(r.axis_id), r.status, std::to_string(r.iteration) + " tasks",
                                 r.stamp.created_by, r.stamp.created_at};
    });
    out.push_back(std::move(s));
  }
  if (shown("jobs")) {
    report::ActivitySection s = section("jobs", "kind");
    auto q = list_query<storage::JobQuery>(f, limit, offset);
    q.status = f.status;
    q.kind = f.kind;
    fill_section(s, f, app.repo.list_jobs(q), limit, [&](const storage::JobRecord& j) {
      return report::ActivityRow{std::to_string(j.id), "/reports/jobs/" + std::to_string(j.id), j.kind,
                                 j.axis_id ? axes(*j.axis_id).first : "—", j.axis_id ? axis_href(*j.axis_id) : "/reports", j.status,
                                 j.status == "running" ? fmt(100.0 * j.progress, "%.0f") + " %: " + j.message : j.message,
                                 j.stamp.created_by, j.stamp.created_at};
    });
    out.push_back(std::move(s));
  }
  if (shown("controllers")) {
    report::ActivitySection s = section("controllers", "kind");
    not_applicable(s, "status", f.status);
    if (s.note.empty()) {
      auto q = list_query<storage::ControllerQuery>(f, limit, offset);
      q.kind = f.kind;
      fill_section(s, f, app.repo.list_controllers(q), limit, [&](const storage::ControllerRecord& c) {
        const std::string& unit = axes(c.axis_id).second;
        std::string detail = c.name;
        if (c.evaluated_rms) {
          detail += (detail.empty() ? "" : " · ") + std::string("evaluated RMS ") + length_text(Json(*c.evaluated_rms), unit) + " (" +
                    std::to_string(c.evaluation_count) + (c.evaluation_count == 1 ? " evaluation)" : " evaluations)");
        }
        return report::ActivityRow{std::to_string(c.id), "/reports/controllers/" + std::to_string(c.id), c.kind, axes(c.axis_id).first,
                                   axis_href(c.axis_id), "—", detail, c.stamp.created_by, c.stamp.created_at};
      });
    }
    out.push_back(std::move(s));
  }
  return out;
}

Response history_page(App& app, const Request& req) {
  report::IndexView v;
  v.version = app.version;
  v.storage = app.repo.backend();
  v.filter = form_as_given(req);
  Filters f;
  try {
    f = parse_filters(app, req);
  } catch (const BadFilter& e) {
    v.filter.message = e.message;
    v.subtitle = "nothing listed: the filter needs fixing";
    v.show_axes = false;
    v.show_trials = false;
    add_axis_options(app, v.filter, std::nullopt);
    return Response::html(400, report::render_index(v));
  }
  add_axis_options(app, v.filter, f.axis);
  v.section = f.section;
  AxisNames axes(app);
  const bool overview = f.section.empty();
  const bool csv = req.accepts("text/csv");
  if (csv && overview) {
    return Response::html(400, report::render_message("Choose a list", "A CSV download is of one list: add section=" +
                                                                           std::string("ilc-sessions, tuning-sessions, jobs, controllers or trials.")));
  }
  const int limit = csv ? kCsvRows : overview ? kOverviewRows : kPageRows;
  const int offset = csv || overview ? 0 : (f.page - 1) * kPageRows;
  auto shown = [&](const std::string& id) { return overview || f.section == id; };
  const std::string summary = filter_summary(f, axes);
  v.subtitle = (overview ? std::string("newest first") : "newest first, page " + std::to_string(f.page)) +
               (summary.empty() ? "" : " · filtered by " + summary);

  v.show_axes = overview;
  if (v.show_axes) {
    storage::AxisQuery aq;
    aq.limit = 200;
    const auto all = app.repo.list_axes(aq);
    for (const auto& a : all.items) {
      if (f.axis && a.id != *f.axis) continue;
      const AxisView view = app.axes.get(app.repo, a.id, app.limits);
      std::string crossover;
      for (const auto& ch : view.loop["channels"]) {
        crossover += (crossover.empty() ? "" : ", ") + (ch["crossover_hz"].is_number() ? fmt(ch["crossover_hz"].get<double>()) + " Hz" : "—");
      }
      v.axes.push_back({std::to_string(a.id), a.name, a.preset.empty() ? "—" : a.preset, fmt(a.sample_time_s * 1e6) + " µs",
                        std::to_string(a.inputs) + " × " + std::to_string(a.outputs), a.structure, crossover, a.stamp.created_at,
                        "/reports/axes/" + std::to_string(a.id)});
    }
    v.axes_total = std::to_string(f.axis ? static_cast<std::int64_t>(v.axes.size()) : all.total);
  }
  v.sections = activity_sections(app, f, limit, offset, axes);
  v.show_trials = shown("trials");
  if (v.show_trials) {
    if (f.kind) v.trials_note = "Trials have no kind; not listed while filtering by kind.";
    if (f.status) v.trials_note = "Trials have no status; not listed while filtering by status.";
    v.trials_total = "—";
    if (v.trials_note.empty()) {
      const auto trials = app.repo.list_trials(list_query<storage::TrialQuery>(f, limit, offset));
      ReferenceNames refs(app.repo);
      for (const auto& t : trials.items) v.trials.push_back(trial_row(t, axes(t.axis_id).first, refs(t.reference_id), axes(t.axis_id).second));
      report::ActivitySection pages;  // the same pagination as the other lists
      pages.anchor = "trials";
      fill_section(pages, f, trials, limit, [](const storage::TrialRecord&) { return report::ActivityRow{}; });
      v.trials_total = pages.total;
      v.trials_more_href = pages.more_href;
      v.trial_pages = pages.pages;
    }
  }
  if (csv) {
    std::string out;
    if (f.section == "trials") {
      out = csv_line({"trial", "axis", "reference", "source", "samples", "rms", "max", "created_at"});
      for (const auto& t : v.trials) out += csv_line({t.id, t.axis, t.reference, t.source, t.length, t.rms, t.max, t.created_at});
    } else {
      const report::ActivitySection& s = v.sections.front();
      out = csv_line({"id", "axis", s.kind_header, "status", "detail", "user", "created_at"});
      for (const auto& r : s.rows) out += csv_line({r.id, r.axis, r.kind, r.status, r.detail, r.user, r.created_at});
    }
    return Response::text(200, "text/csv", out);
  }
  for (auto& s : v.sections)
    if (s.note.empty()) s.csv_href = history_href(f, s.anchor) + "&format=csv";
  if (v.show_trials && v.trials_note.empty()) v.trials_csv_href = history_href(f, "trials") + "&format=csv";
  return Response::html(200, report::render_index(v));
}

}  // namespace

std::vector<report::ActivitySection> axis_activity(App& app, std::int64_t axis_id, int limit) {
  Filters f;
  f.axis = axis_id;
  AxisNames axes(app);
  std::vector<report::ActivitySection> sections = activity_sections(app, f, limit, 0, axes);
  for (auto& s : sections) s.empty_text = "None on this axis yet.";
  return sections;
}

void register_history_report(Router& router, App& app) {
  router.get("/reports", "the lab's tuning history, filterable by axis, user, kind, status, from, to (HTML; ?section= one list, ?page=)",
             [&app](const Request& req) { return history_page(app, req); });
}

}  // namespace fftune::server
