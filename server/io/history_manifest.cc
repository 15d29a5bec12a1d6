// manifest.json of a history archive: every record of a storage::AxisHistory as JSON and back
// (docs/export-format.md lists every field). The opaque JSON documents of the records
// (definition_json, params_json, …) are kept as strings, byte for byte, not re-serialized.
#include <charconv>
#include <cmath>
#include <limits>
#include <set>

#include "server/io/history_archive_internal.h"
#include "storage/common/signal_blob.h"

namespace fftune::server::history_internal {

namespace {

using storage::Id;

// ---- writing ---------------------------------------------------------------------------------

// A double as JSON: finite values as numbers (nlohmann prints the shortest text that reads back
// to the same bits, -0.0 included), the others as the strings "Infinity", "-Infinity", "NaN".
Json number_json(double value) {
  if (std::isnan(value)) return "NaN";
  if (std::isinf(value)) return value > 0 ? "Infinity" : "-Infinity";
  return value;
}

Json optional_number_json(const std::optional<double>& value) { return value ? number_json(*value) : Json(nullptr); }
Json optional_id_json(const std::optional<Id>& value) { return value ? Json(*value) : Json(nullptr); }

class SignalWriter {
 public:
  explicit SignalWriter(std::vector<SignalFile>& files) : files_(files) {}

  Json describe(const Signal& signal, const std::string& what) {
    char name[32];
    std::snprintf(name, sizeof name, "signals/%06lld.f64", static_cast<long long>(files_.size() + 1));
    const std::vector<unsigned char> bytes = storage::encode_signal_blob(signal.samples());
    SignalFile file;
    file.file = name;
    file.what = what;
    file.length = signal.length();
    file.channels = signal.channels();
    file.sample_time_s = signal.sample_time_s();
    file.sha256_hex = sha256_hex(bytes.data(), bytes.size());
    file.source = &signal;
    files_.push_back(file);
    return {{"file", file.file}, {"length", file.length}, {"channels", file.channels},
            {"sample_time_s", number_json(file.sample_time_s)}, {"sha256", file.sha256_hex}};
  }

  Json named(const std::vector<storage::NamedSignal>& signals, const std::string& owner) {
    Json list = Json::array();
    for (const storage::NamedSignal& named : signals) {
      Json entry = describe(named.signal, owner + ".signals." + named.name);
      entry["name"] = named.name;
      list.push_back(std::move(entry));
    }
    return list;
  }

 private:
  std::vector<SignalFile>& files_;
};

std::string at(const char* list, Id id) { return std::string(list) + "[id " + std::to_string(id) + "]"; }

Json axis_json(const storage::AxisRecord& a) {
  return {{"id", a.id}, {"name", a.name}, {"preset", a.preset}, {"sample_time_s", number_json(a.sample_time_s)},
          {"inputs", a.inputs}, {"outputs", a.outputs}, {"structure", a.structure},
          {"definition_json", a.definition_json}, {"created_at", a.stamp.created_at},
          {"created_by", a.stamp.created_by}, {"updated_at", a.updated_at}};
}

Json reference_json(const storage::ReferenceRecord& r, SignalWriter& signals) {
  return {{"id", r.id}, {"name", r.name}, {"kind", r.kind}, {"sample_time_s", number_json(r.sample_time_s)},
          {"params_json", r.params_json}, {"length", r.length}, {"channels", r.channels},
          {"created_at", r.stamp.created_at}, {"created_by", r.stamp.created_by},
          {"signals", signals.named(r.signals, at("references", r.id))}};
}

Json trial_json(const storage::TrialRecord& t, SignalWriter& signals) {
  return {{"id", t.id}, {"axis_id", t.axis_id}, {"reference_id", optional_id_json(t.reference_id)},
          {"source", t.source}, {"applied_json", t.applied_json}, {"metrics_json", t.metrics_json},
          {"sample_time_s", number_json(t.sample_time_s)}, {"length", t.length},
          {"created_at", t.stamp.created_at}, {"created_by", t.stamp.created_by},
          {"signals", signals.named(t.signals, at("trials", t.id))}};
}

Json ilc_session_json(const storage::IlcSessionHistory& h, SignalWriter& signals) {
  const storage::IlcSessionRecord& s = h.session;
  Json iterations = Json::array();
  for (const storage::IlcIterationRecord& i : h.iterations) {
    iterations.push_back({{"iteration", i.iteration}, {"trial_id", i.trial_id}, {"metrics_json", i.metrics_json},
                          {"created_at", i.created_at}});
  }
  Json learned = Json::array();
  for (const storage::IlcSignalRecord& signal : h.signals) {
    Json entry = signals.describe(signal.signal, at("ilc_sessions", s.id) + ".signals[" +
                                                     std::to_string(signal.iteration) + "]");
    entry["iteration"] = signal.iteration;
    learned.push_back(std::move(entry));
  }
  return {{"id", s.id}, {"axis_id", s.axis_id}, {"reference_id", s.reference_id}, {"stage", s.stage},
          {"algorithm", s.algorithm}, {"settings_json", s.settings_json}, {"status", s.status},
          {"status_reason", s.status_reason}, {"iteration", s.iteration}, {"created_at", s.stamp.created_at},
          {"created_by", s.stamp.created_by}, {"updated_at", s.updated_at}, {"iterations", iterations},
          {"signals", learned}};
}

Json job_json(const storage::JobHistory& h, SignalWriter& signals) {
  const storage::JobRecord& j = h.job;
  return {{"id", j.id}, {"kind", j.kind}, {"params_json", j.params_json}, {"axis_id", optional_id_json(j.axis_id)},
          {"status", j.status}, {"progress", number_json(j.progress)}, {"message", j.message}, {"error", j.error},
          {"result_json", j.result_json}, {"cancel_requested", j.cancel_requested}, {"worker", j.worker},
          {"attempts", j.attempts}, {"created_at", j.stamp.created_at}, {"created_by", j.stamp.created_by},
          {"started_at", j.started_at}, {"finished_at", j.finished_at}, {"updated_at", j.updated_at},
          {"lease_expires_at", j.lease_expires_at}, {"signals", signals.named(h.signals, at("jobs", j.id))}};
}

Json evaluation_json(const storage::ControllerEvaluationRecord& e) {
  return {{"id", e.id}, {"controller_id", e.controller_id}, {"reference_id", e.reference_id},
          {"trial_id", optional_id_json(e.trial_id)}, {"job_id", optional_id_json(e.job_id)},
          {"rms", number_json(e.rms)}, {"max_abs", number_json(e.max_abs)}, {"metrics_json", e.metrics_json},
          {"created_at", e.created_at}};
}

Json controller_json(const storage::ControllerHistory& h, SignalWriter& signals) {
  const storage::ControllerRecord& c = h.controller;
  Json evaluations = Json::array();
  for (const storage::ControllerEvaluationRecord& e : h.evaluations) evaluations.push_back(evaluation_json(e));
  return {{"id", c.id}, {"axis_id", c.axis_id}, {"kind", c.kind}, {"name", c.name},
          {"sample_time_s", number_json(c.sample_time_s)}, {"definition_json", c.definition_json},
          {"provenance_json", c.provenance_json}, {"job_id", optional_id_json(c.job_id)},
          {"fit_error", optional_number_json(c.fit_error)}, {"evaluated_rms", optional_number_json(c.evaluated_rms)},
          {"evaluation_count", c.evaluation_count}, {"created_at", c.stamp.created_at},
          {"created_by", c.stamp.created_by}, {"signals", signals.named(h.signals, at("controllers", c.id))},
          {"evaluations", evaluations}};
}

Json tuning_session_json(const storage::TuningSessionHistory& h) {
  const storage::TuningSessionRecord& s = h.session;
  Json tasks = Json::array();
  for (const storage::TuningTaskRecord& t : h.tasks) {
    tasks.push_back({{"iteration", t.iteration}, {"reference_id", t.reference_id}, {"trial_id", t.trial_id},
                     {"theta_json", t.theta_json}, {"metrics_json", t.metrics_json}, {"created_at", t.created_at}});
  }
  return {{"id", s.id}, {"axis_id", s.axis_id}, {"method", s.method}, {"stage", s.stage},
          {"settings_json", s.settings_json}, {"theta_json", s.theta_json}, {"status", s.status},
          {"status_reason", s.status_reason}, {"iteration", s.iteration}, {"created_at", s.stamp.created_at},
          {"created_by", s.stamp.created_by}, {"updated_at", s.updated_at}, {"tasks", tasks}};
}

// ---- reading ---------------------------------------------------------------------------------

constexpr std::int64_t kMaxId = std::numeric_limits<std::int64_t>::max();
constexpr std::int64_t kMaxInt = std::numeric_limits<int>::max();
// A signal's shape as storage accepts it: the blob size N·c·8 must fit (storage::signal_blob_size).
constexpr std::int64_t kMaxChannels = 1 << 16;

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw HistoryArchiveError("manifest.json: " + (path.empty() ? std::string("(top level)") : path) + ": " + what);
}

std::string type_of(const Json& value) { return value.type_name(); }

// A JSON value with its path, read strictly: a missing member or a value of the wrong type fails
// naming the path. Members the format does not know are ignored (newer minor versions add some).
class Node {
 public:
  Node(const Json& value, std::string path) : value_(value), path_(std::move(path)) {}

  const std::string& path() const { return path_; }
  const Json& json() const { return value_; }

  Node field(const char* key) const {
    if (!value_.is_object()) fail(path_, "expected an object, got " + type_of(value_));
    const auto it = value_.find(key);
    if (it == value_.end()) fail(path_, std::string("missing \"") + key + "\"");
    return Node(*it, child(key));
  }

  std::string text(const char* key) const {
    const Node node = field(key);
    if (!node.value_.is_string()) fail(node.path_, "expected a string, got " + type_of(node.value_));
    return node.value_.get<std::string>();
  }

  std::int64_t integer(const char* key, std::int64_t min, std::int64_t max) const {
    return field(key).as_integer(min, max);
  }

  std::optional<std::int64_t> optional_integer(const char* key, std::int64_t min, std::int64_t max) const {
    const Node node = field(key);
    if (node.value_.is_null()) return std::nullopt;
    return node.as_integer(min, max);
  }

  double number(const char* key) const { return field(key).as_number(); }

  std::optional<double> optional_number(const char* key) const {
    const Node node = field(key);
    if (node.value_.is_null()) return std::nullopt;
    return node.as_number();
  }

  bool boolean(const char* key) const {
    const Node node = field(key);
    if (!node.value_.is_boolean()) fail(node.path_, "expected true or false, got " + type_of(node.value_));
    return node.value_.get<bool>();
  }

  /// The array's elements; the path of element i is "PATH[i]".
  std::vector<Node> array(const char* key) const {
    const Node node = field(key);
    if (!node.value_.is_array()) fail(node.path_, "expected an array, got " + type_of(node.value_));
    std::vector<Node> items;
    items.reserve(node.value_.size());
    for (std::size_t i = 0; i < node.value_.size(); ++i) {
      items.emplace_back(node.value_[i], node.path_ + "[" + std::to_string(i) + "]");
    }
    return items;
  }

 private:
  std::string child(const char* key) const { return path_.empty() ? std::string(key) : path_ + "." + key; }

  std::int64_t as_integer(std::int64_t min, std::int64_t max) const {
    std::int64_t value = 0;
    if (value_.is_number_unsigned()) {
      const auto raw = value_.get<std::uint64_t>();
      if (raw > static_cast<std::uint64_t>(kMaxId)) fail(path_, "is out of range");
      value = static_cast<std::int64_t>(raw);
    } else if (value_.is_number_integer()) {
      value = value_.get<std::int64_t>();
    } else {
      fail(path_, "expected an integer, got " + (value_.is_number() ? value_.dump() : type_of(value_)));
    }
    if (value < min || value > max) {
      fail(path_, "is " + std::to_string(value) + ", must be within " + std::to_string(min) + " … " +
                      std::to_string(max));
    }
    return value;
  }

  double as_number() const {
    if (value_.is_number()) return value_.get<double>();
    if (value_.is_string()) {
      const std::string& text = value_.get_ref<const std::string&>();
      if (text == "Infinity") return std::numeric_limits<double>::infinity();
      if (text == "-Infinity") return -std::numeric_limits<double>::infinity();
      if (text == "NaN") return std::numeric_limits<double>::quiet_NaN();
    }
    fail(path_, "expected a number (or \"Infinity\", \"-Infinity\", \"NaN\"), got " + value_.dump());
  }

  const Json& value_;
  std::string path_;
};

bool is_signal_file_name(const std::string& name) {
  constexpr std::string_view kPrefix = "signals/";
  if (name.size() <= kPrefix.size() || name.size() > 200 || name.compare(0, kPrefix.size(), kPrefix) != 0) return false;
  for (std::size_t i = kPrefix.size(); i < name.size(); ++i) {
    const char c = name[i];
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
                    c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

bool is_sha256_hex(const std::string& text) {
  if (text.size() != 64) return false;
  for (const char c : text) {
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  }
  return true;
}

class SignalReader {
 public:
  explicit SignalReader(std::vector<SignalFile>& files) : files_(files) {}

  /// Reads the signal descriptor at node; target is filled once the entry is read.
  void expect(const Node& node, Signal* target, const std::string& what) {
    SignalFile file;
    file.file = node.text("file");
    if (!is_signal_file_name(file.file)) {
      fail(node.path() + ".file", "\"" + file.file + "\" is not a signal file name (signals/ and letters, digits, . _ -)");
    }
    if (!names_.insert(file.file).second) fail(node.path() + ".file", "\"" + file.file + "\" is named twice");
    file.what = what;
    file.length = node.integer("length", 0, std::numeric_limits<std::int64_t>::max() / (8 * kMaxChannels));
    file.channels = node.integer("channels", 1, kMaxChannels);
    file.sample_time_s = node.number("sample_time_s");
    if (!(std::isfinite(file.sample_time_s) && file.sample_time_s > 0)) {
      fail(node.path() + ".sample_time_s", "must be finite and > 0");
    }
    file.sha256_hex = node.text("sha256");
    if (!is_sha256_hex(file.sha256_hex)) fail(node.path() + ".sha256", "expected 64 lowercase hex digits");
    file.target = target;
    files_.push_back(std::move(file));
  }

  /// A list of named signals; the vector is sized first so that the targets stay put.
  std::vector<storage::NamedSignal> named(const Node& owner, const std::string& what) {
    const std::vector<Node> items = owner.array("signals");
    std::vector<storage::NamedSignal> signals;
    signals.reserve(items.size());
    for (const Node& item : items) signals.push_back(storage::NamedSignal{item.text("name"), Signal::zeros(0, 1, 1.0)});
    for (std::size_t i = 0; i < items.size(); ++i) {
      expect(items[i], &signals[i].signal, what + ".signals." + signals[i].name);
    }
    return signals;
  }

 private:
  std::vector<SignalFile>& files_;
  std::set<std::string> names_;
};

storage::Stamp read_stamp(const Node& node) { return storage::Stamp{node.text("created_at"), node.text("created_by")}; }

int small_integer(const Node& node, const char* key, int min = 0) {
  return static_cast<int>(node.integer(key, min, kMaxInt));
}

storage::AxisRecord read_axis(const Node& n) {
  storage::AxisRecord a;
  a.id = n.integer("id", 1, kMaxId);
  a.name = n.text("name");
  a.preset = n.text("preset");
  a.sample_time_s = n.number("sample_time_s");
  a.inputs = small_integer(n, "inputs");
  a.outputs = small_integer(n, "outputs");
  a.structure = n.text("structure");
  a.definition_json = n.text("definition_json");
  a.stamp = read_stamp(n);
  a.updated_at = n.text("updated_at");
  return a;
}

storage::ReferenceRecord read_reference(const Node& n) {
  storage::ReferenceRecord r;
  r.id = n.integer("id", 1, kMaxId);
  r.name = n.text("name");
  r.kind = n.text("kind");
  r.sample_time_s = n.number("sample_time_s");
  r.params_json = n.text("params_json");
  r.length = n.integer("length", 0, kMaxId);
  r.channels = small_integer(n, "channels");
  r.stamp = read_stamp(n);
  return r;
}

storage::TrialRecord read_trial(const Node& n) {
  storage::TrialRecord t;
  t.id = n.integer("id", 1, kMaxId);
  t.axis_id = n.integer("axis_id", 1, kMaxId);
  t.reference_id = n.optional_integer("reference_id", 1, kMaxId);
  t.source = n.text("source");
  t.applied_json = n.text("applied_json");
  t.metrics_json = n.text("metrics_json");
  t.sample_time_s = n.number("sample_time_s");
  t.length = n.integer("length", 0, kMaxId);
  t.stamp = read_stamp(n);
  return t;
}

storage::IlcSessionRecord read_ilc_session(const Node& n) {
  storage::IlcSessionRecord s;
  s.id = n.integer("id", 1, kMaxId);
  s.axis_id = n.integer("axis_id", 1, kMaxId);
  s.reference_id = n.integer("reference_id", 1, kMaxId);
  s.stage = n.text("stage");
  s.algorithm = n.text("algorithm");
  s.settings_json = n.text("settings_json");
  s.status = n.text("status");
  s.status_reason = n.text("status_reason");
  s.iteration = small_integer(n, "iteration");
  s.stamp = read_stamp(n);
  s.updated_at = n.text("updated_at");
  return s;
}

storage::JobRecord read_job(const Node& n) {
  storage::JobRecord j;
  j.id = n.integer("id", 1, kMaxId);
  j.kind = n.text("kind");
  j.params_json = n.text("params_json");
  j.axis_id = n.optional_integer("axis_id", 1, kMaxId);
  j.status = n.text("status");
  j.progress = n.number("progress");
  j.message = n.text("message");
  j.error = n.text("error");
  j.result_json = n.text("result_json");
  j.cancel_requested = n.boolean("cancel_requested");
  j.worker = n.text("worker");
  j.attempts = small_integer(n, "attempts");
  j.stamp = read_stamp(n);
  j.started_at = n.text("started_at");
  j.finished_at = n.text("finished_at");
  j.updated_at = n.text("updated_at");
  j.lease_expires_at = n.text("lease_expires_at");
  return j;
}

storage::ControllerEvaluationRecord read_evaluation(const Node& n) {
  storage::ControllerEvaluationRecord e;
  e.id = n.integer("id", 1, kMaxId);
  e.controller_id = n.integer("controller_id", 1, kMaxId);
  e.reference_id = n.integer("reference_id", 1, kMaxId);
  e.trial_id = n.optional_integer("trial_id", 1, kMaxId);
  e.job_id = n.optional_integer("job_id", 1, kMaxId);
  e.rms = n.number("rms");
  e.max_abs = n.number("max_abs");
  e.metrics_json = n.text("metrics_json");
  e.created_at = n.text("created_at");
  return e;
}

storage::ControllerRecord read_controller(const Node& n) {
  storage::ControllerRecord c;
  c.id = n.integer("id", 1, kMaxId);
  c.axis_id = n.integer("axis_id", 1, kMaxId);
  c.kind = n.text("kind");
  c.name = n.text("name");
  c.sample_time_s = n.number("sample_time_s");
  c.definition_json = n.text("definition_json");
  c.provenance_json = n.text("provenance_json");
  c.job_id = n.optional_integer("job_id", 1, kMaxId);
  c.fit_error = n.optional_number("fit_error");
  c.evaluated_rms = n.optional_number("evaluated_rms");
  c.evaluation_count = small_integer(n, "evaluation_count");
  c.stamp = read_stamp(n);
  return c;
}

storage::TuningSessionRecord read_tuning_session(const Node& n) {
  storage::TuningSessionRecord s;
  s.id = n.integer("id", 1, kMaxId);
  s.axis_id = n.integer("axis_id", 1, kMaxId);
  s.method = n.text("method");
  s.stage = n.text("stage");
  s.settings_json = n.text("settings_json");
  s.theta_json = n.text("theta_json");
  s.status = n.text("status");
  s.status_reason = n.text("status_reason");
  s.iteration = small_integer(n, "iteration");
  s.stamp = read_stamp(n);
  s.updated_at = n.text("updated_at");
  return s;
}

storage::TuningTaskRecord read_task(const Node& n) {
  storage::TuningTaskRecord t;
  t.iteration = small_integer(n, "iteration");
  t.reference_id = n.integer("reference_id", 1, kMaxId);
  t.trial_id = n.integer("trial_id", 1, kMaxId);
  t.theta_json = n.text("theta_json");
  t.metrics_json = n.text("metrics_json");
  t.created_at = n.text("created_at");
  return t;
}

// "MAJOR.MINOR" → {major, minor}; nullopt if it is not that.
std::optional<std::pair<int, int>> parse_version(const std::string& text) {
  const std::size_t dot = text.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == text.size()) return std::nullopt;
  int major = 0;
  int minor = 0;
  const char* begin = text.data();
  const char* end = begin + text.size();
  const auto [major_end, major_error] = std::from_chars(begin, begin + dot, major);
  const auto [minor_end, minor_error] = std::from_chars(begin + dot + 1, end, minor);
  if (major_error != std::errc() || major_end != begin + dot || minor_error != std::errc() || minor_end != end ||
      major < 0 || minor < 0) {
    return std::nullopt;
  }
  return std::pair{major, minor};
}

void read_header(const Node& root, HistoryArchiveHeader& header) {
  if (!root.json().is_object()) fail("", "expected a JSON object, got " + type_of(root.json()));
  const std::string format = root.text("format");
  if (format != kHistoryFormatName) {
    fail("format", "is \"" + format + "\", not \"" + kHistoryFormatName + "\": this is not an fftune history export");
  }
  header.format_version = root.text("format_version");
  const std::optional<std::pair<int, int>> version = parse_version(header.format_version);
  if (!version) fail("format_version", "\"" + header.format_version + "\" is not MAJOR.MINOR");
  if (version->first != kHistoryFormatMajor) {
    throw HistoryArchiveError("the file is in format version " + header.format_version + " (" +
                              (version->first > kHistoryFormatMajor ? "newer than" : "older than") +
                              " this fftuned, which reads " + std::to_string(kHistoryFormatMajor) + ".x)" +
                              (version->first > kHistoryFormatMajor ? "; import it with a newer fftuned" : ""));
  }
  header.fftune_version = root.text("fftune_version");
  header.schema_version = static_cast<int>(root.integer("schema_version", 0, kMaxInt));
  header.source_backend = root.text("source_backend");
  header.exported_at = root.text("exported_at");
}

}  // namespace

Json history_to_manifest(const storage::AxisHistory& history, const HistoryArchiveHeader& header,
                         std::vector<SignalFile>& files) {
  SignalWriter signals(files);
  Json references = Json::array();
  for (const storage::ReferenceRecord& r : history.references) references.push_back(reference_json(r, signals));
  Json trials = Json::array();
  for (const storage::TrialRecord& t : history.trials) trials.push_back(trial_json(t, signals));
  Json ilc_sessions = Json::array();
  for (const storage::IlcSessionHistory& s : history.ilc_sessions) ilc_sessions.push_back(ilc_session_json(s, signals));
  Json jobs = Json::array();
  for (const storage::JobHistory& j : history.jobs) jobs.push_back(job_json(j, signals));
  Json controllers = Json::array();
  for (const storage::ControllerHistory& c : history.controllers) controllers.push_back(controller_json(c, signals));
  Json tuning_sessions = Json::array();
  for (const storage::TuningSessionHistory& s : history.tuning_sessions) tuning_sessions.push_back(tuning_session_json(s));
  Json detached = Json::array();
  for (const storage::DetachedLink& link : history.detached_links) {
    detached.push_back({{"record", link.record}, {"id", link.id}, {"field", link.field}, {"target_id", link.target_id}});
  }
  return {{"format", kHistoryFormatName},
          {"format_version", std::to_string(kHistoryFormatMajor) + "." + std::to_string(kHistoryFormatMinor)},
          {"fftune_version", header.fftune_version},
          {"schema_version", header.schema_version},
          {"source_backend", header.source_backend},
          {"exported_at", header.exported_at},
          {"axis_id", history.axis.id},
          {"records",
           {{"axis", axis_json(history.axis)},
            {"references", references},
            {"trials", trials},
            {"ilc_sessions", ilc_sessions},
            {"jobs", jobs},
            {"controllers", controllers},
            {"tuning_sessions", tuning_sessions}}},
          {"detached_links", detached}};
}

void manifest_to_history(const Json& manifest, HistoryArchive& archive, std::vector<SignalFile>& files) {
  const Node root(manifest, "");
  read_header(root, archive.header);
  storage::AxisHistory& history = archive.history;
  SignalReader signals(files);
  const Node records = root.field("records");
  history.axis = read_axis(records.field("axis"));
  if (root.integer("axis_id", 1, kMaxId) != history.axis.id) fail("axis_id", "differs from records.axis.id");

  // Every vector is sized before its signals' targets are taken, and never resized after.
  const std::vector<Node> references = records.array("references");
  history.references.reserve(references.size());
  for (const Node& node : references) {
    history.references.push_back(read_reference(node));
    history.references.back().signals = signals.named(node, at("references", history.references.back().id));
  }
  const std::vector<Node> trials = records.array("trials");
  history.trials.reserve(trials.size());
  for (const Node& node : trials) {
    history.trials.push_back(read_trial(node));
    history.trials.back().signals = signals.named(node, at("trials", history.trials.back().id));
  }
  const std::vector<Node> sessions = records.array("ilc_sessions");
  history.ilc_sessions.reserve(sessions.size());
  for (const Node& node : sessions) {
    storage::IlcSessionHistory& session = history.ilc_sessions.emplace_back();
    session.session = read_ilc_session(node);
    for (const Node& item : node.array("iterations")) {
      session.iterations.push_back(storage::IlcIterationRecord{small_integer(item, "iteration"),
                                                               item.integer("trial_id", 1, kMaxId),
                                                               item.text("metrics_json"), item.text("created_at")});
    }
    const std::vector<Node> learned = node.array("signals");
    session.signals.reserve(learned.size());
    for (const Node& item : learned) {
      session.signals.push_back(storage::IlcSignalRecord{small_integer(item, "iteration"), Signal::zeros(0, 1, 1.0)});
    }
    for (std::size_t i = 0; i < learned.size(); ++i) {
      signals.expect(learned[i], &session.signals[i].signal,
                     at("ilc_sessions", session.session.id) + ".signals[" + std::to_string(session.signals[i].iteration) + "]");
    }
  }
  const std::vector<Node> jobs = records.array("jobs");
  history.jobs.reserve(jobs.size());
  for (const Node& node : jobs) {
    storage::JobHistory& job = history.jobs.emplace_back();
    job.job = read_job(node);
    job.signals = signals.named(node, at("jobs", job.job.id));
  }
  const std::vector<Node> controllers = records.array("controllers");
  history.controllers.reserve(controllers.size());
  for (const Node& node : controllers) {
    storage::ControllerHistory& controller = history.controllers.emplace_back();
    controller.controller = read_controller(node);
    controller.signals = signals.named(node, at("controllers", controller.controller.id));
    for (const Node& item : node.array("evaluations")) controller.evaluations.push_back(read_evaluation(item));
  }
  for (const Node& node : records.array("tuning_sessions")) {
    storage::TuningSessionHistory& session = history.tuning_sessions.emplace_back();
    session.session = read_tuning_session(node);
    for (const Node& item : node.array("tasks")) session.tasks.push_back(read_task(item));
  }
  for (const Node& node : root.array("detached_links")) {
    history.detached_links.push_back(storage::DetachedLink{node.text("record"), node.integer("id", 1, kMaxId),
                                                           node.text("field"), node.integer("target_id", 1, kMaxId)});
  }
}

}  // namespace fftune::server::history_internal
