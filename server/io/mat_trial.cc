#include "server/io/mat_trial.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <set>

#include "server/http/problem.h"
#include "server/io/mat_file.h"
#include "server/json/trial_json.h"

namespace fftune::server {
namespace {

using io::MatError;
using io::MatErrorKind;
using io::MatContents;
using io::MatVariableInfo;

/// A variable name from a file as it may appear in an error text: printable ASCII, at most 63
/// characters (a hostile file's names are arbitrary bytes).
std::string shown(std::string_view name) {
  std::string out;
  for (char ch : name.substr(0, 63)) out += (ch >= 0x20 && ch < 0x7f) ? ch : '?';
  if (name.size() > 63) out += "…";
  return out;
}

std::string field_of(const std::string& variable) { return "mat." + shown(variable); }

/// "err_x, pos_x, Ts" (file order, at most 30).
std::string listing(const MatContents& reader) {
  const auto& vars = reader.variables();
  if (vars.empty()) return "the file has no variables";
  std::string s = "the file has: ";
  for (std::size_t i = 0; i < vars.size() && i < 30; ++i) s += (i ? ", " : "") + shown(vars[i].name);
  if (vars.size() > 30) s += ", … (" + std::to_string(vars.size() - 30) + " more)";
  return s;
}

ApiError from_mat_error(const MatError& e) {
  switch (e.kind()) {
    case MatErrorKind::kUnsupported: return ApiError(415, "Unsupported Media Type", e.what(), "mat");
    case MatErrorKind::kSystem: throw std::runtime_error(e.what());  // a 500 without details
    default: return ApiError::bad_request(e.what(), e.variable().empty() ? "mat" : field_of(e.variable()));
  }
}

/// " (e)" when the variable is not named after its signal, for texts that name both.
std::string role(const std::string& variable, const std::string& signal) {
  return variable == signal ? "" : " (" + signal + ")";
}

std::string wrong_class_text(const MatVariableInfo& v, const std::string& signal, const std::string& wanted) {
  std::string why;
  switch (v.klass) {
    case io::MatClass::kSparse: why = "; store it full (full(x))"; break;
    case io::MatClass::kLogical: why = "; convert it (double(x))"; break;
    case io::MatClass::kChar: why = "; it holds text"; break;
    case io::MatClass::kCell:
    case io::MatClass::kStruct: why = "; take the numeric array out of it"; break;
    default: break;
  }
  if (v.complex) why = "; a signal must be real";
  return "variable \"" + shown(v.name) + "\"" + role(v.name, signal) + " is " + v.describe() + ", not " + wanted + why;
}

/// "e(17)" or "e(17,2)", MATLAB's 1-based index of the sample.
std::string matlab_index(const std::string& name, const Eigen::MatrixXd& m, Eigen::Index row, Eigen::Index col) {
  if (m.cols() == 1) return shown(name) + "(" + std::to_string(row + 1) + ")";
  if (m.rows() == 1) return shown(name) + "(" + std::to_string(col + 1) + ")";
  return shown(name) + "(" + std::to_string(row + 1) + "," + std::to_string(col + 1) + ")";
}

void require_finite(const std::string& name, const std::string& signal, const Eigen::MatrixXd& m) {
  for (Eigen::Index c = 0; c < m.cols(); ++c) {
    for (Eigen::Index r = 0; r < m.rows(); ++r) {
      const double x = m(r, c);
      if (!std::isfinite(x)) {
        throw ApiError::bad_request("variable \"" + shown(name) + "\"" + role(name, signal) + " has a non-finite value (" +
                                        (std::isnan(x) ? "NaN" : x > 0 ? "Inf" : "-Inf") + ") at " + matlab_index(name, m, r, c),
                                    field_of(name));
      }
    }
  }
}

/// The variable that holds `signal`: the map's, else the signal's own name unless the map uses
/// that name for something else. Empty if none.
std::string variable_for(const std::string& signal, const MatVariableMap& map, const std::set<std::string>& mapped_variables) {
  if (auto it = map.variables.find(signal); it != map.variables.end()) return it->second;
  if (mapped_variables.count(signal)) return "";
  return signal;
}

double read_scalar(const MatContents& reader, const MatVariableInfo& v, const std::string& signal) {
  if (!v.real_numeric() || v.dims.size() != 2 || v.numel() != 1) {
    throw ApiError::bad_request(wrong_class_text(v, signal, "a real numeric scalar (the sample time in s)"), field_of(v.name));
  }
  const double x = reader.read_real_matrix(v.name, 1)(0, 0);
  if (!std::isfinite(x) || !(x > 0)) {
    throw ApiError::bad_request("variable \"" + shown(v.name) + "\"" + role(v.name, signal) + " must be a sample time > 0 in s (got " +
                                    std::to_string(x) + ")",
                                field_of(v.name));
  }
  return x;
}

std::string seconds(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", x);
  return buf;
}

}  // namespace

MatVariableMap parse_mat_map(const std::vector<std::string>& parameters) {
  MatVariableMap map;
  std::set<std::string> variables;
  for (const std::string& parameter : parameters) {
    std::size_t start = 0;
    while (start <= parameter.size()) {
      std::size_t comma = parameter.find(',', start);
      if (comma == std::string::npos) comma = parameter.size();
      const std::string pair = parameter.substr(start, comma - start);
      start = comma + 1;
      if (pair.empty()) continue;
      const std::size_t colon = pair.find(':');
      if (colon == std::string::npos) {
        throw ApiError::bad_request("'" + shown(pair) + "' is not signal:variable (e.g. map=e:err_x,y:pos_x)", "map");
      }
      const std::string signal = pair.substr(0, colon), variable = pair.substr(colon + 1);
      bool known = signal == "t" || signal == "Ts";
      for (const auto& s : trial_signal_names()) known = known || s == signal;
      if (!known) throw ApiError::bad_request("unknown signal '" + shown(signal) + "'; known: r, y, e, u_ff, u_fb, t, Ts", "map");
      if (!io::is_mat_variable_name(variable)) {
        throw ApiError::bad_request("'" + shown(variable) + "' (for " + signal +
                                        ") is not a MATLAB variable name (a letter, then letters, digits or _)",
                                    "map");
      }
      if (map.variables.count(signal)) throw ApiError::bad_request("signal " + signal + " is mapped twice", "map");
      if (!variables.insert(variable).second) {
        throw ApiError::bad_request("variable " + variable + " is mapped to two signals", "map");
      }
      map.variables[signal] = variable;
    }
  }
  return map;
}

storage::NewTrial trial_from_mat(std::string_view bytes, const TrialContext& c, const MatVariableMap& map, const Json& applied) {
  require_valid_applied(applied);
  try {
    std::set<std::string> mapped_variables;
    for (const auto& [_, v] : map.variables) mapped_variables.insert(v);
    // What may be read, and how much of it: each signal's variable up to the sample limit times
    // its channels, Ts and dt one number, t one per sample. The file is read in a child process.
    std::map<std::string, std::size_t> wanted;
    const auto max_samples = static_cast<std::size_t>(c.limits.max_samples);
    for (const std::string& signal : trial_signal_names()) {
      const std::string variable = variable_for(signal, map, mapped_variables);
      if (!variable.empty()) wanted[variable] = max_samples * static_cast<std::size_t>(expected_channels(signal, c));
    }
    for (const std::string& ts : {variable_for("Ts", map, mapped_variables), std::string("dt")}) {
      if (!ts.empty() && !wanted.count(ts)) wanted[ts] = 1;
    }
    if (const std::string t = variable_for("t", map, mapped_variables); !t.empty() && !wanted.count(t)) wanted[t] = max_samples;
    const MatContents reader = io::read_mat_file(bytes, wanted);
    const auto missing = [&](const std::string& variable, const std::string& signal) {
      if (variable.empty()) {  // its own name is the map's variable for another signal
        return ApiError::bad_request(signal + " has no variable: the map uses \"" + signal + "\" for another signal; name " + signal +
                                         "'s with ?map=" + signal + ":NAME (" + listing(reader) + ")",
                                     "map");
      }
      const bool mapped = map.variables.count(signal) > 0;
      std::string text = "variable \"" + variable + "\" is missing";
      if (mapped) text += " (map gives it for " + signal + ")";
      text += "; " + listing(reader);
      // MATLAB names are case-sensitive: say so when only the case differs ("E" for e).
      const auto lower = [](std::string s) {
        for (char& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
        return s;
      };
      for (const auto& v : reader.variables()) {
        if (v.name != variable && lower(v.name) == lower(variable)) {
          text += " (names are case-sensitive: \"" + shown(v.name) + "\" is not \"" + variable + "\"; ?map=" + signal + ":" +
                  shown(v.name) + ")";
          return ApiError::bad_request(text, field_of(variable));
        }
      }
      if (!mapped) text += " (name the variable that holds " + signal + " with ?map=" + signal + ":NAME)";
      return ApiError::bad_request(text, field_of(variable));
    };

    // The signals.
    std::map<std::string, Eigen::MatrixXd> signals;
    std::map<std::string, std::string> source_of;  // signal → variable
    for (const std::string& signal : trial_signal_names()) {
      const std::string variable = variable_for(signal, map, mapped_variables);
      const MatVariableInfo* v = variable.empty() ? nullptr : reader.find(variable);
      if (!v) {
        if (signal == "e" || map.variables.count(signal)) throw missing(variable, signal);
        continue;
      }
      const int want = expected_channels(signal, c);
      const std::string shape = want == 1 ? "a real numeric vector (N×1 or 1×N)" : "a real numeric N×" + std::to_string(want) + " matrix";
      if (!v->real_numeric() || v->dims.size() != 2) throw ApiError::bad_request(wrong_class_text(*v, signal, shape), field_of(variable));
      const std::size_t rows = v->dims[0], cols = v->dims[1];
      if (rows == 0 || cols == 0) {
        throw ApiError::bad_request("variable \"" + variable + "\"" + role(variable, signal) + " is empty (" + v->describe() + ")",
                                    field_of(variable));
      }
      const bool vector = rows == 1 || cols == 1;
      if (want == 1 ? !vector : cols != static_cast<std::size_t>(want)) {
        std::string text = "variable \"" + variable + "\"" + role(variable, signal) + " is " + v->describe() + "; the axis needs " +
                           shape + " for " + signal;
        if (want > 1 && rows == static_cast<std::size_t>(want)) text += " (one column per channel: transpose it, " + variable + ".')";
        throw ApiError::bad_request(text, field_of(variable));
      }
      const std::size_t length = want == 1 ? rows * cols : rows;
      if (static_cast<std::int64_t>(length) > c.limits.max_samples) {
        throw ApiError::bad_request("variable \"" + variable + "\"" + role(variable, signal) + " has " + std::to_string(length) +
                                        " samples, more than the limit of " + std::to_string(c.limits.max_samples),
                                    field_of(variable));
      }
      Eigen::MatrixXd m = reader.read_real_matrix(variable, rows * cols);
      require_finite(variable, signal, m);
      if (want == 1 && m.rows() == 1) m.transposeInPlace();
      signals[signal] = std::move(m);
      source_of[signal] = variable;
    }

    // Lengths: every signal as long as e, and e as long as the reference.
    const std::string& e_var = source_of["e"];
    const Eigen::Index N = signals["e"].rows();
    for (const auto& [signal, m] : signals) {
      if (m.rows() != N) {
        throw ApiError::bad_request("variable \"" + source_of[signal] + "\"" + role(source_of[signal], signal) + " has " +
                                        std::to_string(m.rows()) + " samples but \"" + e_var + "\"" + role(e_var, "e") + " has " +
                                        std::to_string(N),
                                    field_of(source_of[signal]));
      }
    }
    if (c.reference && c.reference->length != N) {
      throw ApiError::bad_request("variable \"" + e_var + "\"" + role(e_var, "e") + " has " + std::to_string(N) + " samples but reference " +
                                      std::to_string(c.reference->id) + " has " + std::to_string(c.reference->length),
                                  field_of(e_var));
    }
    if (!c.reference && !signals.count("r") && !signals.count("y")) {
      throw ApiError::bad_request("the reference is unknown: give ?reference_id= or a variable r or y (" + listing(reader) + ")",
                                  "reference_id");
    }

    // The sample time: Ts (or dt) and t, each optional, each checked against the axis's.
    const double T = c.axis.sample_time_s;
    std::string ts_var = variable_for("Ts", map, mapped_variables);
    if (!map.variables.count("Ts") && !reader.find("Ts") && !mapped_variables.count("dt")) ts_var = "dt";
    if (const MatVariableInfo* v = ts_var.empty() ? nullptr : reader.find(ts_var)) {
      const double ts = read_scalar(reader, *v, "Ts");
      if (std::abs(ts - T) > 1e-6 * T) {
        throw ApiError::bad_request("variable \"" + ts_var + "\" says the sample time is " + seconds(ts) + " s but axis " +
                                        std::to_string(c.axis.id) + " samples at " + seconds(T) + " s",
                                    field_of(ts_var));
      }
    } else if (map.variables.count("Ts")) {
      throw missing(ts_var, "Ts");
    }
    const std::string t_var = variable_for("t", map, mapped_variables);
    if (const MatVariableInfo* v = t_var.empty() ? nullptr : reader.find(t_var)) {
      if (!v->real_numeric() || v->dims.size() != 2 || (v->dims[0] != 1 && v->dims[1] != 1)) {
        throw ApiError::bad_request(wrong_class_text(*v, "t", "a real numeric vector of sample times"), field_of(t_var));
      }
      if (v->numel() != static_cast<std::size_t>(N)) {
        throw ApiError::bad_request("variable \"" + t_var + "\"" + role(t_var, "t") + " has " + std::to_string(v->numel()) +
                                        " samples but \"" + e_var + "\"" + role(e_var, "e") + " has " + std::to_string(N),
                                    field_of(t_var));
      }
      const Eigen::MatrixXd t = reader.read_real_matrix(t_var, v->numel());
      require_finite(t_var, "t", t);
      const Eigen::Map<const Eigen::VectorXd> tv(t.data(), t.size());
      for (Eigen::Index k = 1; k < tv.size(); ++k) {
        if (std::abs(tv(k) - tv(k - 1) - T) > 1e-6 * T + 1e-9 * std::abs(tv(k))) {
          throw ApiError::bad_request("variable \"" + t_var + "\"" + role(t_var, "t") + " does not step by the axis sample time " +
                                          seconds(T) + " s: " + t_var + "(" + std::to_string(k + 1) + ") − " + t_var + "(" +
                                          std::to_string(k) + ") = " + seconds(tv(k) - tv(k - 1)) + " s",
                                      field_of(t_var));
        }
      }
    } else if (map.variables.count("t")) {
      throw missing(t_var, "t");
    }
    return trial_from_upload_signals(std::move(signals), c, "mat.", applied);
  } catch (const MatError& e) {
    throw from_mat_error(e);
  }
}

std::string trial_to_mat(const storage::TrialRecord& trial, const std::string& axis_name) {
  io::MatWriter w(io::MatVersion::kV5, true);
  for (const std::string& name : trial_signal_names()) {
    if (const Signal* s = find_signal(trial, name)) w.add_matrix(name, s->samples());
  }
  Eigen::VectorXd t(trial.length);
  for (Eigen::Index k = 0; k < t.size(); ++k) t(k) = static_cast<double>(k) * trial.sample_time_s;
  w.add_matrix("t", t);
  w.add_scalar("Ts", trial.sample_time_s);
  w.add_scalar("trial_id", static_cast<double>(trial.id));
  w.add_scalar("axis_id", static_cast<double>(trial.axis_id));
  w.add_text("axis_name", axis_name);
  if (trial.reference_id) {
    w.add_scalar("reference_id", static_cast<double>(*trial.reference_id));
  } else {
    w.add_matrix("reference_id", Eigen::MatrixXd(0, 0));
  }
  w.add_text("source", trial.source);
  w.add_text("created_at", trial.stamp.created_at);
  w.add_text("created_by", trial.stamp.created_by);
  return w.bytes();
}

std::string job_signal_to_mat(const storage::JobRecord& job, const std::string& name, const Signal& signal) {
  io::MatWriter w(io::MatVersion::kV5, true);
  std::string variable = io::mat_variable_name(name);
  // The fixed variables keep their names; a signal that would clash gets a suffix.
  for (const char* fixed : {"t", "Ts", "job_id", "job_kind", "signal_name"}) {
    if (variable == fixed) variable += "_signal";
  }
  w.add_matrix(variable, signal.samples());
  w.add_matrix("t", signal.times_s());
  w.add_scalar("Ts", signal.sample_time_s());
  w.add_scalar("job_id", static_cast<double>(job.id));
  w.add_text("job_kind", job.kind);
  w.add_text("signal_name", name);
  return w.bytes();
}

MatVariableMap mat_map_of(const Request& request) {
  std::vector<std::string> maps;
  for (const auto& [key, value] : request.query) {
    if (key == "map") maps.push_back(value);
  }
  return parse_mat_map(maps);
}

}  // namespace fftune::server
