#include "server/json/trial_json.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>

#include "core/common/format.h"
#include "core/metrics/metrics.h"
#include "server/http/problem.h"
#include "server/json/axis_json.h"

namespace fftune::server {
namespace {

const char* const kOrder[] = {"r", "y", "e", "u_ff", "u_fb"};

/// Completes r/y from each other and the reference, checks lengths and channels, builds the record.
storage::NewTrial assemble(std::map<std::string, Eigen::MatrixXd> signals, const TrialContext& c, const std::string& prefix,
                           Json applied, const std::string& source) {
  const std::string ep = prefix + "e";
  if (!signals.count("e")) throw ApiError::bad_request("the tracking error e is required", ep);
  const Eigen::Index N = signals["e"].rows();
  const double T = c.axis.sample_time_s;
  if (c.reference) {
    if (std::abs(c.reference->sample_time_s - T) > 1e-12 * T) {
      throw ApiError::bad_request("the reference's sample time " + std::to_string(c.reference->sample_time_s) +
                                      " s differs from the axis's " + std::to_string(T) + " s",
                                  "reference_id");
    }
    if (c.reference->length != N) {
      throw ApiError::bad_request("has " + std::to_string(N) + " samples but reference " + std::to_string(c.reference->id) +
                                      " has " + std::to_string(c.reference->length),
                                  ep);
    }
    if (!signals.count("r")) {
      Eigen::MatrixXd r = Eigen::MatrixXd::Zero(N, c.model.plant.outputs());
      for (const auto& s : c.reference->signals) {
        if (s.name == "position") {
          if (s.signal.channels() > r.cols()) {
            throw ApiError::bad_request("the reference has " + std::to_string(s.signal.channels()) +
                                            " channels but the axis only " + std::to_string(r.cols()) + " outputs",
                                        "reference_id");
          }
          r.leftCols(s.signal.channels()) = s.signal.samples();
        }
      }
      signals["r"] = r;
    }
  }
  for (const auto& [name, m] : signals) {
    const int want = expected_channels(name, c);
    if (m.cols() != want) {
      throw ApiError::bad_request("has " + std::to_string(m.cols()) + " channels; the axis needs " + std::to_string(want),
                                  prefix + name);
    }
    if (m.rows() != N) {
      throw ApiError::bad_request("has " + std::to_string(m.rows()) + " samples but e has " + std::to_string(N), prefix + name);
    }
  }
  // Finite samples can still give non-finite results (found by fuzz_trial_csv): r = y + e and
  // y = r − e overflow near ±1.8e308, and so does the 2-norm of e when sqrt(Σ e²) itself exceeds
  // the largest double (the metrics sum without intermediate overflow). Nothing non-finite is
  // stored: such trials are refused naming the signal.
  const auto completed = [&](const std::string& name, const char* how) {
    if (!signals[name].allFinite()) {
      throw ApiError::bad_request("overflows when completed as " + std::string(how) + ": the values are too large", prefix + name);
    }
  };
  if (!signals.count("r") && signals.count("y")) {
    signals["r"] = signals["y"] + signals["e"];
    completed("r", "y + e");
  }
  if (!signals.count("y") && signals.count("r")) {
    signals["y"] = signals["r"] - signals["e"];
    completed("y", "r − e");
  }
  if (!signals.count("r")) {
    throw ApiError::bad_request("give reference_id, signals.r or signals.y so that the reference is known", prefix + "r");
  }
  storage::NewTrial t;
  if (N > 0) {
    const ErrorMetrics metrics = error_metrics(Signal(signals["e"], T));
    if (!metrics.two_norm.allFinite()) {
      throw ApiError::bad_request("is too large for its error metrics (the 2-norm overflows; |e| is up to " +
                                      format_number(metrics.max_abs.maxCoeff()) + ")",
                                  ep);
    }
    t.metrics_json = dump(error_metrics_json(metrics));
  } else {
    t.metrics_json = "{}";
  }
  t.axis_id = c.axis.id;
  if (c.reference) t.reference_id = c.reference->id;
  t.source = source;
  t.applied_json = dump(applied.is_null() ? Json::object() : applied);
  t.sample_time_s = T;
  t.length = N;
  for (const char* name : kOrder) {
    auto it = signals.find(name);
    if (it != signals.end()) t.signals.push_back({name, Signal(std::move(it->second), T)});
  }
  return t;
}

/// The "applied" object of an upload body ({} when absent).
Json upload_applied(const Json& body) {
  Json applied = body.contains("applied") ? body["applied"] : Json::object();
  require_valid_applied(applied);
  return applied;
}

Json per_channel(const Eigen::VectorXd& v) {
  if (v.size() == 1) return v(0);
  return std::vector<double>(v.data(), v.data() + v.size());
}

bool parse_double(std::string_view s, double& out) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  if (s.empty()) return false;
  if (s.front() == '+') s.remove_prefix(1);
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && end == s.data() + s.size() && std::isfinite(out);
}

/// The comma-separated cells of a line into `cells` (its storage reused from line to line).
void split_line(std::string_view line, std::vector<std::string_view>& cells) {
  cells.clear();
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    cells.push_back(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
}

std::vector<std::string_view> split_line(std::string_view line) {
  std::vector<std::string_view> cells;
  split_line(line, cells);
  return cells;
}

}  // namespace

const std::vector<std::string>& trial_signal_names() {
  static const std::vector<std::string> names(std::begin(kOrder), std::end(kOrder));
  return names;
}

int expected_channels(const std::string& name, const TrialContext& c) {
  if (name == "u_fb") return c.model.plant.inputs();
  if (name == "u_ff") return c.model.structure == FeedforwardStructure::kParallel ? c.model.plant.inputs() : c.model.plant.outputs();
  return c.model.plant.outputs();
}

storage::NewTrial trial_from_upload_signals(std::map<std::string, Eigen::MatrixXd> signals, const TrialContext& context,
                                            const std::string& field_prefix, const Json& applied) {
  return assemble(std::move(signals), context, field_prefix, applied, "lab");
}

storage::NewTrial trial_from_upload_json(const Json& body, const TrialContext& c) {
  const Json& signals_json = require_field(body, "signals", "");
  if (!signals_json.is_object()) throw ApiError::bad_request("must be an object of signals", "signals");
  std::map<std::string, Eigen::MatrixXd> signals;
  for (const auto& [name, value] : signals_json.items()) {
    bool known = false;
    for (const char* k : kOrder) known = known || name == k;
    if (!known) throw ApiError::bad_request("unknown signal; known: r, y, e, u_ff, u_fb", "signals." + name);
    signals[name] = as_channels(value, "signals." + name, c.limits);
  }
  return assemble(std::move(signals), c, "signals.", upload_applied(body), "lab");
}

storage::NewTrial trial_from_upload(TrialUploadBody upload, const TrialContext& c) {
  if (!upload.signals) return trial_from_upload_json(upload.body, c);
  return assemble(std::move(*upload.signals), c, "signals.", upload_applied(upload.body), "lab");
}

storage::NewTrial trial_from_csv(const std::string& csv, const TrialContext& c, const Json& applied) {
  require_valid_applied(applied);
  std::string_view text(csv);
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // a UTF-8 byte-order mark (Excel writes one)
  std::vector<std::string_view> lines;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (!line.empty()) lines.push_back(line);
    start = end + 1;
  }
  if (lines.size() < 2) throw ApiError::bad_request("CSV needs a header row and at least one data row", "csv");
  if (static_cast<std::int64_t>(lines.size() - 1) > c.limits.max_samples) {
    throw ApiError::bad_request("more than " + std::to_string(c.limits.max_samples) + " rows", "csv");
  }
  // Header: name or name_i per column.
  struct Column {
    std::string signal;
    int channel;
    std::string header;  // as written, for the error texts
  };
  std::vector<Column> columns;
  std::map<std::string, int> channels;
  int time_column = -1;
  const auto header = split_line(lines[0]);
  if (header.size() == 1 && lines[0].find(';') != std::string_view::npos) {
    throw ApiError::bad_request("the header row has no commas but semicolons: separate the columns with commas (t,e,y,…)",
                                "csv.header");
  }
  double number = 0.0;
  if (parse_double(header[0], number)) {
    throw ApiError::bad_request("the first line must be a header row naming the columns (t, r, y, e, u_ff, u_fb; MIMO e_0, e_1, …); "
                                "it starts with the number '" + std::string(header[0].substr(0, 40)) + "'",
                                "csv.header");
  }
  for (std::size_t i = 0; i < header.size(); ++i) {
    std::string h(header[i]);
    while (!h.empty() && (h.back() == ' ' || h.back() == '\t')) h.pop_back();
    while (!h.empty() && (h.front() == ' ' || h.front() == '\t')) h.erase(h.begin());
    if (h.size() >= 2 && h.front() == '"' && h.back() == '"') h = h.substr(1, h.size() - 2);  // "e" as spreadsheets quote it
    const std::string shown = h.substr(0, 40);
    if (h.empty()) throw ApiError::bad_request("column " + std::to_string(i + 1) + " of the header row has no name", "csv.header");
    if (h == "t") {
      if (time_column >= 0) throw ApiError::bad_request("column t is given twice (columns " + std::to_string(time_column + 1) +
                                                            " and " + std::to_string(i + 1) + ")", "csv.header");
      time_column = static_cast<int>(i);
      columns.push_back({"t", 0, h});
      continue;
    }
    std::string name = h;
    int channel = 0;
    const std::size_t us = h.rfind('_');
    if (us != std::string::npos && us + 1 < h.size() && std::isdigit(static_cast<unsigned char>(h[us + 1]))) {
      const std::string tail = h.substr(us + 1);
      bool digits = tail.size() <= 4;
      for (char ch : tail) digits = digits && std::isdigit(static_cast<unsigned char>(ch));
      if (digits) {
        name = h.substr(0, us);
        channel = std::stoi(tail);
      }
    }
    bool known = false;
    for (const char* k : kOrder) known = known || name == k;
    if (!known) {
      throw ApiError::bad_request("unknown column '" + shown + "' (column " + std::to_string(i + 1) +
                                      "); known: t, r, y, e, u_ff, u_fb (MIMO: e_0, e_1, …)",
                                  "csv.header");
    }
    if (channel >= c.limits.max_channels) throw ApiError::bad_request("channel index too large in '" + shown + "'", "csv.header");
    columns.push_back({name, channel, shown});
    channels[name] = std::max(channels[name], channel + 1);
  }
  const Eigen::Index N = static_cast<Eigen::Index>(lines.size() - 1);
  std::map<std::string, Eigen::MatrixXd> signals;
  for (const auto& [name, n] : channels) signals[name] = Eigen::MatrixXd::Zero(N, n);
  std::map<std::string, std::vector<bool>> seen;
  for (const auto& col : columns) {
    if (col.signal == "t") continue;
    auto& s = seen[col.signal];
    s.resize(static_cast<std::size_t>(channels[col.signal]), false);
    if (s[static_cast<std::size_t>(col.channel)]) throw ApiError::bad_request("column " + col.header + " is given twice", "csv.header");
    s[static_cast<std::size_t>(col.channel)] = true;
  }
  for (const auto& [name, s] : seen) {
    for (std::size_t ch = 0; ch < s.size(); ++ch) {
      if (!s[ch]) throw ApiError::bad_request("missing column " + name + "_" + std::to_string(ch), "csv.header");
    }
  }
  std::string header_list;
  for (const auto& col : columns) header_list += (header_list.empty() ? "" : ", ") + col.header;
  Eigen::VectorXd t(time_column >= 0 ? N : 0);
  // Where each column's values go: its signal's channel, or t (no map look-up per cell).
  std::vector<double*> into;
  for (const auto& col : columns) into.push_back(col.signal == "t" ? t.data() : signals[col.signal].col(col.channel).data());
  std::vector<std::string_view> cells;
  for (Eigen::Index row = 0; row < N; ++row) {
    split_line(lines[static_cast<std::size_t>(row + 1)], cells);
    if (cells.size() != columns.size()) {
      throw ApiError::bad_request("line " + std::to_string(row + 2) + " has " + std::to_string(cells.size()) + " cells, the header " +
                                      std::to_string(columns.size()) + " (" + header_list + ")",
                                  "csv");
    }
    for (std::size_t i = 0; i < cells.size(); ++i) {
      double x = 0.0;
      if (!parse_double(cells[i], x)) {
        throw ApiError::bad_request("line " + std::to_string(row + 2) + ", column " + std::to_string(i + 1) + " (" + columns[i].header +
                                        "): not a finite number: '" + std::string(cells[i].substr(0, 40)) + "'",
                                    "csv");
      }
      into[i][row] = x;
    }
  }
  if (time_column >= 0 && N >= 2) {
    const double T = c.axis.sample_time_s;
    for (Eigen::Index k = 1; k < N; ++k) {
      if (std::abs(t(k) - t(k - 1) - T) > 1e-6 * T + 1e-9 * std::abs(t(k))) {
        throw ApiError::bad_request("column t is not sampled at the axis sample time " + std::to_string(T) + " s (line " +
                                        std::to_string(k + 2) + ")",
                                    "csv.t");
      }
    }
  }
  return assemble(std::move(signals), c, "csv.", applied, "lab");
}

storage::NewTrial trial_from_simulation(const TrialSignals& s, const TrialContext& c, const Json& applied) {
  std::map<std::string, Eigen::MatrixXd> signals{
      {"r", s.r.samples()}, {"y", s.y.samples()}, {"e", s.e.samples()}, {"u_ff", s.u_ff.samples()}, {"u_fb", s.u_fb.samples()}};
  return assemble(std::move(signals), c, "", applied, "sim");
}

Json error_metrics_json(const ErrorMetrics& m) {
  return {{"rms", per_channel(m.rms)}, {"max", per_channel(m.max_abs)}, {"two_norm", per_channel(m.two_norm)}};
}

Json error_metrics_json(const Signal& e) {
  if (e.length() == 0) return Json::object();
  return error_metrics_json(error_metrics(e));
}

const Signal* find_signal(const storage::TrialRecord& trial, const std::string& name) {
  for (const auto& s : trial.signals) {
    if (s.name == name) return &s.signal;
  }
  return nullptr;
}

Json trial_to_json(const storage::TrialRecord& t) {
  Json j = {{"id", t.id},
            {"axis_id", t.axis_id},
            {"reference_id", t.reference_id ? Json(*t.reference_id) : Json(nullptr)},
            {"source", t.source},
            {"sample_time", t.sample_time_s},
            {"length", t.length},
            {"duration_s", static_cast<double>(t.length) * t.sample_time_s},
            {"applied", Json::parse(t.applied_json)},
            {"metrics", Json::parse(t.metrics_json)},
            {"plots", {"error"}},
            {"created_at", t.stamp.created_at},
            {"created_by", t.stamp.created_by}};
  return j;
}

Json trial_signals_to_json(const storage::TrialRecord& t) {
  Json j = {{"sample_time", t.sample_time_s}, {"length", t.length}};
  for (const auto& s : t.signals) j[s.name] = channels_to_json(s.signal.samples());
  return j;
}

std::string signals_csv(const std::vector<std::pair<std::string, const Signal*>>& columns, double sample_time_s) {
  std::string out = "t";
  std::vector<std::pair<const Eigen::MatrixXd*, Eigen::Index>> cols;
  Eigen::Index length = 0;
  for (const auto& [name, s] : columns) {
    length = std::max(length, s->length());
    for (Eigen::Index c = 0; c < s->channels(); ++c) {
      out += ",";
      out += s->channels() == 1 ? name : name + "_" + std::to_string(c);
      cols.push_back({&s->samples(), c});
    }
  }
  out += "\n";
  out.reserve(out.size() + static_cast<std::size_t>(length) * (cols.size() + 1) * 24);
  char buffer[32];
  for (Eigen::Index k = 0; k < length; ++k) {
    auto [p, ec] = std::to_chars(buffer, buffer + sizeof buffer, static_cast<double>(k) * sample_time_s);
    out.append(buffer, p);
    for (const auto& [m, c] : cols) {
      out += ',';
      if (k < m->rows()) {
        auto [q, ec2] = std::to_chars(buffer, buffer + sizeof buffer, (*m)(k, c));  // shortest round-trip form
        out.append(buffer, q);
      }
    }
    out += '\n';
  }
  return out;
}

std::string trial_signals_to_csv(const storage::TrialRecord& t) {
  std::vector<std::pair<std::string, const Signal*>> columns;
  for (const char* name : kOrder)
    if (const Signal* s = find_signal(t, name)) columns.push_back({name, s});
  return signals_csv(columns, t.sample_time_s);
}

std::string feedforward_csv(const Signal& u) { return signals_csv({{"u_ff", &u}}, u.sample_time_s()); }

void require_valid_applied(const Json& applied, const std::string& field) {
  if (!applied.is_object()) throw ApiError::bad_request("must be an object", field);
  const std::string text = dump(applied);
  if (text.size() > kMaxAppliedBytes) {
    throw ApiError::bad_request("holds " + std::to_string(text.size()) + " bytes; at most " + std::to_string(kMaxAppliedBytes) +
                                    " (what was applied, not data: upload signals as signals)",
                                field);
  }
  if (scan_json_shape(text).max_depth > kMaxAppliedDepth) {
    throw ApiError::bad_request("nests deeper than " + std::to_string(kMaxAppliedDepth) + " levels", field);
  }
}

}  // namespace fftune::server
