#pragma once
/// @file
/// HTML report pages (mustache templates via mstch; every {{value}} is HTML-escaped). The server
/// gathers the data into these views; the pages need no JavaScript and print cleanly.

#include <optional>
#include <string>
#include <vector>

namespace fftune::report {

struct Link {
  std::string text;
  std::string href;
};

struct AxisRow {
  std::string id, name, preset, sample_time, channels, structure, crossover, created_at, href;
};

struct TrialRow {
  std::string id, axis, axis_href, reference, source, length, rms, max, created_at, plot_href, plot_large_href, csv_href, json_href;
};

struct KeyValue {
  std::string key, value;
};

struct ActivityRow {
  std::string id, href, kind, axis, axis_href, status, detail, user, created_at;
};

struct Option {
  std::string value, text;
  bool selected = false;
};

/// The history filter form, echoed as the user gave it (every value is escaped on output).
struct HistoryFilter {
  std::string axis, user, kind, status, from, to;
  std::vector<Option> axes;    ///< the axis choices ("" = all)
  std::string message;         ///< what is wrong with the filter, if anything
  bool active = false;         ///< some filter is set
};

/// One list of the history (ILC sessions, tuning sessions, jobs, controllers).
struct ActivitySection {
  std::string anchor, heading, total;
  std::string kind_header = "kind";  ///< what the kind column holds ("algorithm", "method", …)
  std::string note;                  ///< why the list is not shown (a filter it has no field for)
  std::vector<ActivityRow> rows;
  std::string more_href;             ///< the whole list, paginated, when more than shown
  std::string csv_href;              ///< the list (newest 1000) as CSV
  std::vector<Link> pages;
  std::string empty_text;
};

struct IndexView {
  std::string version;
  std::string storage;
  std::string subtitle;              ///< what is shown: "newest first", "jobs, page 2 of 4", …
  std::string section;               ///< one list only (paginated), or "" for the overview
  HistoryFilter filter;
  bool show_axes = true;
  std::vector<AxisRow> axes;
  std::string axes_total;
  std::vector<ActivitySection> sections;
  bool show_trials = true;
  std::string trials_note;
  std::vector<TrialRow> trials;
  std::string trials_total;
  std::string trials_more_href;
  std::string trials_csv_href;
  std::vector<Link> trial_pages;
};

/// A generic report document: facts, then sections with a table and/or figures. Used for ILC
/// sessions and jobs (one layout per job kind is assembled by the server from these parts).
struct Table {
  std::vector<std::string> headers;
  std::vector<std::vector<std::string>> rows;
  std::vector<bool> numeric;         ///< per column: right-aligned
  std::string csv_href;              ///< download link, if any
};

struct Figure {
  std::string src, large_href, data_href, caption, alt;
  int width = 1000, height = 600;
};

struct AxisView {
  std::string id, name, title;
  std::vector<KeyValue> facts;     ///< sample time, structure, units, preset, I/O, simulator
  std::string description;
  std::vector<KeyValue> models;    ///< "plant zeros" → "…", "plant poles" → "…", …
  std::vector<KeyValue> loop;      ///< crossover, margins, peak sensitivity
  std::string bode_href, bode_large_href;
  std::vector<TrialRow> trials;
  std::string trials_total;
  std::vector<Link> pages;         ///< pagination of the trials table
  std::vector<ActivitySection> activity;  ///< its sessions, jobs and controllers
  std::optional<Figure> evaluations;      ///< evaluated error over time, if any evaluation exists
  std::string compare_href;               ///< the compare page of its newest controllers, if any
};

struct Section {
  std::string heading;
  std::string text;
  std::vector<KeyValue> facts;
  std::vector<Table> tables;
  std::vector<Figure> figures;
};

struct DocumentView {
  std::string title;
  std::string subtitle;
  std::vector<KeyValue> facts;
  std::vector<Section> sections;
  int refresh_seconds = 0;           ///< > 0: the page reloads itself (a running job)
  std::vector<Link> links;           ///< related pages (axis, session, job JSON)
};

std::string render_index(const IndexView& view);
std::string render_document(const DocumentView& view);
std::string render_axis(const AxisView& view);
/// A page for errors (404, 400): title and message.
std::string render_message(const std::string& title, const std::string& message);
/// The login form (token in a password field, POST /login); `next` is the page to return to,
/// `message` an error to show above the form (empty for none).
std::string render_login(const std::string& next, const std::string& message);

}  // namespace fftune::report
