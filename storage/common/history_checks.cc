#include "storage/common/history_checks.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <set>
#include <string_view>

#include "core/common/error.h"
#include "storage/common/record_checks.h"

namespace fftune::storage {

namespace {

constexpr std::array<std::string_view, 5> kJobStatuses = {"queued", "running", "succeeded", "failed", "cancelled"};

std::string at(const char* list, Id id) { return std::string(list) + "[id " + std::to_string(id) + "]"; }

// Runs a create_* check, prefixing the field it names with the record's path.
template <typename Check>
void checked(const std::string& path, Check check) {
  try {
    check();
  } catch (const InvalidArgument& error) {
    throw InvalidArgument(path + "." + error.field(), error.reason());
  }
}

void require_on_axis(Id axis_id, Id record_axis_id, const std::string& path) {
  FFTUNE_CHECK_ARG(record_axis_id == axis_id, path + ".axis_id",
                   "is " + std::to_string(record_axis_id) + ", the history is of axis " + std::to_string(axis_id));
}

void require_member(const std::set<Id>& ids, Id id, const std::string& field, const char* what) {
  FFTUNE_CHECK_ARG(ids.count(id) > 0, field,
                   std::string(what) + " " + std::to_string(id) + " is not in the history");
}

void require_new_id(std::set<Id>& ids, Id id, const std::string& path) {
  FFTUNE_CHECK_ARG(id > 0, path + ".id", "must be > 0, is " + std::to_string(id));
  FFTUNE_CHECK_ARG(ids.insert(id).second, path, "two records have id " + std::to_string(id));
}

NewTrial as_new_trial(const TrialRecord& trial) {
  NewTrial candidate;
  candidate.axis_id = trial.axis_id;
  candidate.length = trial.length;
  candidate.signals = trial.signals;
  return candidate;
}

std::string first_signal_difference(const std::vector<NamedSignal>& a, const std::vector<NamedSignal>& b) {
  if (a.size() != b.size()) return "signals";
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].name != b[i].name) return "signals";
    if (!same_signal(a[i].signal, b[i].signal)) return "signals." + a[i].name;
  }
  return "";
}

bool same_optional(const std::optional<double>& a, const std::optional<double>& b) {
  if (a.has_value() != b.has_value()) return false;
  return !a || same_value(*a, *b);
}

// Collects the first differing field: each check(name, equal) is a no-op once one was found.
class Diff {
 public:
  Diff& operator()(const char* field, bool equal) {
    if (field_.empty() && !equal) field_ = field;
    return *this;
  }
  Diff& nested(const std::string& field) {
    if (field_.empty()) field_ = field;
    return *this;
  }
  const std::string& result() const { return field_; }

 private:
  std::string field_;
};

std::string stamp_difference(const Stamp& a, const Stamp& b) {
  if (a.created_at != b.created_at) return "created_at";
  if (a.created_by != b.created_by) return "created_by";
  return "";
}

}  // namespace

bool same_value(double a, double b) noexcept { return a == b || (std::isnan(a) && std::isnan(b)); }

bool same_signal(const Signal& a, const Signal& b) noexcept {
  const double ta = a.sample_time_s();
  const double tb = b.sample_time_s();
  if (std::memcmp(&ta, &tb, sizeof ta) != 0) return false;
  if (a.length() != b.length() || a.channels() != b.channels()) return false;
  const auto bytes = static_cast<std::size_t>(a.samples().size()) * sizeof(double);
  return bytes == 0 || std::memcmp(a.samples().data(), b.samples().data(), bytes) == 0;
}

std::string first_difference(const AxisRecord& a, const AxisRecord& b) {
  Diff diff;
  diff("id", a.id == b.id)("name", a.name == b.name)("preset", a.preset == b.preset);
  diff("sample_time_s", same_value(a.sample_time_s, b.sample_time_s))("inputs", a.inputs == b.inputs);
  diff("outputs", a.outputs == b.outputs)("structure", a.structure == b.structure);
  diff("definition_json", a.definition_json == b.definition_json);
  if (const std::string stamp = stamp_difference(a.stamp, b.stamp); !stamp.empty()) diff.nested(stamp);
  diff("updated_at", a.updated_at == b.updated_at);
  return diff.result();
}

std::string first_difference(const ReferenceRecord& a, const ReferenceRecord& b) {
  Diff diff;
  diff("id", a.id == b.id)("name", a.name == b.name)("kind", a.kind == b.kind);
  diff("sample_time_s", same_value(a.sample_time_s, b.sample_time_s))("params_json", a.params_json == b.params_json);
  diff("length", a.length == b.length)("channels", a.channels == b.channels);
  if (const std::string stamp = stamp_difference(a.stamp, b.stamp); !stamp.empty()) diff.nested(stamp);
  if (const std::string signals = first_signal_difference(a.signals, b.signals); !signals.empty()) diff.nested(signals);
  return diff.result();
}

std::string first_difference(const TrialRecord& a, const TrialRecord& b) {
  Diff diff;
  diff("id", a.id == b.id)("axis_id", a.axis_id == b.axis_id)("reference_id", a.reference_id == b.reference_id);
  diff("source", a.source == b.source)("applied_json", a.applied_json == b.applied_json);
  diff("metrics_json", a.metrics_json == b.metrics_json);
  diff("sample_time_s", same_value(a.sample_time_s, b.sample_time_s))("length", a.length == b.length);
  if (const std::string stamp = stamp_difference(a.stamp, b.stamp); !stamp.empty()) diff.nested(stamp);
  if (const std::string signals = first_signal_difference(a.signals, b.signals); !signals.empty()) diff.nested(signals);
  return diff.result();
}

std::string first_difference(const IlcSessionHistory& ha, const IlcSessionHistory& hb) {
  const IlcSessionRecord& a = ha.session;
  const IlcSessionRecord& b = hb.session;
  Diff diff;
  diff("id", a.id == b.id)("axis_id", a.axis_id == b.axis_id)("reference_id", a.reference_id == b.reference_id);
  diff("stage", a.stage == b.stage)("algorithm", a.algorithm == b.algorithm);
  diff("settings_json", a.settings_json == b.settings_json)("status", a.status == b.status);
  diff("status_reason", a.status_reason == b.status_reason)("iteration", a.iteration == b.iteration);
  if (const std::string stamp = stamp_difference(a.stamp, b.stamp); !stamp.empty()) diff.nested(stamp);
  diff("updated_at", a.updated_at == b.updated_at);
  diff("iterations", ha.iterations.size() == hb.iterations.size());
  for (std::size_t i = 0; i < ha.iterations.size() && i < hb.iterations.size(); ++i) {
    const IlcIterationRecord& x = ha.iterations[i];
    const IlcIterationRecord& y = hb.iterations[i];
    if (x.iteration != y.iteration || x.trial_id != y.trial_id || x.metrics_json != y.metrics_json ||
        x.created_at != y.created_at) {
      diff.nested("iterations[" + std::to_string(x.iteration) + "]");
    }
  }
  diff("signals", ha.signals.size() == hb.signals.size());
  for (std::size_t i = 0; i < ha.signals.size() && i < hb.signals.size(); ++i) {
    if (ha.signals[i].iteration != hb.signals[i].iteration ||
        !same_signal(ha.signals[i].signal, hb.signals[i].signal)) {
      diff.nested("signals[" + std::to_string(ha.signals[i].iteration) + "]");
    }
  }
  return diff.result();
}

std::string first_difference(const JobHistory& ha, const JobHistory& hb) {
  const JobRecord& a = ha.job;
  const JobRecord& b = hb.job;
  Diff diff;
  diff("id", a.id == b.id)("kind", a.kind == b.kind)("params_json", a.params_json == b.params_json);
  diff("axis_id", a.axis_id == b.axis_id)("status", a.status == b.status);
  diff("progress", same_value(a.progress, b.progress))("message", a.message == b.message)("error", a.error == b.error);
  diff("result_json", a.result_json == b.result_json)("cancel_requested", a.cancel_requested == b.cancel_requested);
  diff("worker", a.worker == b.worker)("attempts", a.attempts == b.attempts);
  if (const std::string stamp = stamp_difference(a.stamp, b.stamp); !stamp.empty()) diff.nested(stamp);
  diff("started_at", a.started_at == b.started_at)("finished_at", a.finished_at == b.finished_at);
  diff("updated_at", a.updated_at == b.updated_at)("lease_expires_at", a.lease_expires_at == b.lease_expires_at);
  if (const std::string signals = first_signal_difference(ha.signals, hb.signals); !signals.empty()) diff.nested(signals);
  return diff.result();
}

std::string first_difference(const ControllerEvaluationRecord& a, const ControllerEvaluationRecord& b) {
  Diff diff;
  diff("id", a.id == b.id)("controller_id", a.controller_id == b.controller_id);
  diff("reference_id", a.reference_id == b.reference_id)("trial_id", a.trial_id == b.trial_id);
  diff("job_id", a.job_id == b.job_id)("rms", same_value(a.rms, b.rms))("max_abs", same_value(a.max_abs, b.max_abs));
  diff("metrics_json", a.metrics_json == b.metrics_json)("created_at", a.created_at == b.created_at);
  return diff.result();
}

std::string first_difference(const ControllerHistory& ha, const ControllerHistory& hb) {
  const ControllerRecord& a = ha.controller;
  const ControllerRecord& b = hb.controller;
  Diff diff;
  diff("id", a.id == b.id)("axis_id", a.axis_id == b.axis_id)("kind", a.kind == b.kind)("name", a.name == b.name);
  diff("sample_time_s", same_value(a.sample_time_s, b.sample_time_s));
  diff("definition_json", a.definition_json == b.definition_json);
  diff("provenance_json", a.provenance_json == b.provenance_json)("job_id", a.job_id == b.job_id);
  diff("fit_error", same_optional(a.fit_error, b.fit_error))("evaluated_rms", same_optional(a.evaluated_rms, b.evaluated_rms));
  diff("evaluation_count", a.evaluation_count == b.evaluation_count);
  if (const std::string stamp = stamp_difference(a.stamp, b.stamp); !stamp.empty()) diff.nested(stamp);
  if (const std::string signals = first_signal_difference(ha.signals, hb.signals); !signals.empty()) diff.nested(signals);
  diff("evaluations", ha.evaluations.size() == hb.evaluations.size());
  for (std::size_t i = 0; i < ha.evaluations.size() && i < hb.evaluations.size(); ++i) {
    if (const std::string field = first_difference(ha.evaluations[i], hb.evaluations[i]); !field.empty()) {
      diff.nested("evaluations[id " + std::to_string(ha.evaluations[i].id) + "]." + field);
    }
  }
  return diff.result();
}

std::string first_difference(const TuningSessionHistory& ha, const TuningSessionHistory& hb) {
  const TuningSessionRecord& a = ha.session;
  const TuningSessionRecord& b = hb.session;
  Diff diff;
  diff("id", a.id == b.id)("axis_id", a.axis_id == b.axis_id)("method", a.method == b.method);
  diff("stage", a.stage == b.stage)("settings_json", a.settings_json == b.settings_json);
  diff("theta_json", a.theta_json == b.theta_json)("status", a.status == b.status);
  diff("status_reason", a.status_reason == b.status_reason)("iteration", a.iteration == b.iteration);
  if (const std::string stamp = stamp_difference(a.stamp, b.stamp); !stamp.empty()) diff.nested(stamp);
  diff("updated_at", a.updated_at == b.updated_at);
  diff("tasks", ha.tasks.size() == hb.tasks.size());
  for (std::size_t i = 0; i < ha.tasks.size() && i < hb.tasks.size(); ++i) {
    const TuningTaskRecord& x = ha.tasks[i];
    const TuningTaskRecord& y = hb.tasks[i];
    if (x.iteration != y.iteration || x.reference_id != y.reference_id || x.trial_id != y.trial_id ||
        x.theta_json != y.theta_json || x.metrics_json != y.metrics_json || x.created_at != y.created_at) {
      diff.nested("tasks[" + std::to_string(x.iteration) + "]");
    }
  }
  return diff.result();
}

std::string history_conflict_message(const char* kind, Id id, const std::string& field) {
  return std::string(kind) + " " + std::to_string(id) + " exists in the target with different content (" + field +
         " differs); nothing was imported";
}

void require_importable_history(const AxisHistory& history) {
  const Id axis_id = history.axis.id;
  FFTUNE_CHECK_ARG(axis_id > 0, "axis.id", "must be > 0, is " + std::to_string(axis_id));

  std::set<Id> references;
  for (const ReferenceRecord& reference : history.references) {
    const std::string path = at("references", reference.id);
    require_new_id(references, reference.id, path);
    checked(path, [&] { require_uniform_shape(reference.signals); });
    if (!reference.signals.empty()) {
      FFTUNE_CHECK_ARG(reference.length == reference.signals.front().signal.length() &&
                           reference.channels == reference.signals.front().signal.channels(),
                       path + ".length", "the record's length and channels differ from its signals'");
    }
  }
  std::set<Id> trials;
  for (const TrialRecord& trial : history.trials) {
    const std::string path = at("trials", trial.id);
    require_new_id(trials, trial.id, path);
    require_on_axis(axis_id, trial.axis_id, path);
    if (trial.reference_id) require_member(references, *trial.reference_id, path + ".reference_id", "reference");
    checked(path, [&] { require_valid_trial(as_new_trial(trial)); });
  }
  std::set<Id> jobs;
  for (const JobHistory& job : history.jobs) {
    const std::string path = at("jobs", job.job.id);
    require_new_id(jobs, job.job.id, path);
    FFTUNE_CHECK_ARG(job.job.axis_id.has_value(), path + ".axis_id",
                     "is null, the history is of axis " + std::to_string(axis_id));
    require_on_axis(axis_id, *job.job.axis_id, path);
    FFTUNE_CHECK_ARG(std::find(kJobStatuses.begin(), kJobStatuses.end(), job.job.status) != kJobStatuses.end(),
                     path + ".status", "is \"" + job.job.status + "\", not a job status");
    FFTUNE_CHECK_ARG(job.job.progress >= 0.0 && job.job.progress <= 1.0, path + ".progress", "must be within 0 … 1");
    FFTUNE_CHECK_ARG(job.job.attempts >= 0, path + ".attempts", "must be >= 0");
    checked(path, [&] { require_unique_names(job.signals); });
  }
  std::set<Id> sessions;
  for (const IlcSessionHistory& session : history.ilc_sessions) {
    const std::string path = at("ilc_sessions", session.session.id);
    require_new_id(sessions, session.session.id, path);
    require_on_axis(axis_id, session.session.axis_id, path);
    require_member(references, session.session.reference_id, path + ".reference_id", "reference");
    FFTUNE_CHECK_ARG(session.session.iteration >= 0, path + ".iteration", "must be >= 0");
    std::set<Id> iterations;
    for (const IlcIterationRecord& iteration : session.iterations) {
      const std::string item = path + ".iterations[" + std::to_string(iteration.iteration) + "]";
      FFTUNE_CHECK_ARG(iteration.iteration >= 0 && iterations.insert(iteration.iteration).second, item,
                       "two iterations (or a negative one) numbered " + std::to_string(iteration.iteration));
      require_member(trials, iteration.trial_id, item + ".trial_id", "trial");
    }
    std::set<Id> signals;
    for (const IlcSignalRecord& signal : session.signals) {
      FFTUNE_CHECK_ARG(signal.iteration >= 0 && signals.insert(signal.iteration).second,
                       path + ".signals[" + std::to_string(signal.iteration) + "]",
                       "two signals (or a negative one) of iteration " + std::to_string(signal.iteration));
    }
  }
  std::set<Id> tuning_sessions;
  for (const TuningSessionHistory& session : history.tuning_sessions) {
    const std::string path = at("tuning_sessions", session.session.id);
    require_new_id(tuning_sessions, session.session.id, path);
    require_on_axis(axis_id, session.session.axis_id, path);
    checked(path, [&] {
      NewTuningSession candidate;
      candidate.method = session.session.method;
      candidate.stage = session.session.stage;
      require_valid_tuning_session(candidate);
    });
    FFTUNE_CHECK_ARG(session.session.iteration >= 0, path + ".iteration", "must be >= 0");
    std::set<Id> iterations;
    for (const TuningTaskRecord& task : session.tasks) {
      const std::string item = path + ".tasks[" + std::to_string(task.iteration) + "]";
      FFTUNE_CHECK_ARG(task.iteration >= 0 && iterations.insert(task.iteration).second, item,
                       "two tasks (or a negative one) numbered " + std::to_string(task.iteration));
      require_member(references, task.reference_id, item + ".reference_id", "reference");
      require_member(trials, task.trial_id, item + ".trial_id", "trial");
    }
  }
  std::set<Id> controllers;
  std::set<Id> evaluations;
  for (const ControllerHistory& controller : history.controllers) {
    const ControllerRecord& record = controller.controller;
    const std::string path = at("controllers", record.id);
    require_new_id(controllers, record.id, path);
    require_on_axis(axis_id, record.axis_id, path);
    if (record.job_id) require_member(jobs, *record.job_id, path + ".job_id", "job");
    checked(path, [&] {
      NewController candidate;
      candidate.sample_time_s = record.sample_time_s;
      candidate.fit_error = record.fit_error;
      candidate.signals = controller.signals;
      require_valid_controller(candidate);
    });
    FFTUNE_CHECK_ARG(record.evaluation_count >= 0, path + ".evaluation_count", "must be >= 0");
    FFTUNE_CHECK_ARG((record.evaluation_count == 0) == !record.evaluated_rms.has_value(), path + ".evaluated_rms",
                     "must be null exactly when evaluation_count is 0");
    if (record.evaluated_rms) checked(path, [&] { require_magnitude(*record.evaluated_rms, "evaluated_rms"); });
    for (const ControllerEvaluationRecord& evaluation : controller.evaluations) {
      const std::string item = path + "." + at("evaluations", evaluation.id);
      require_new_id(evaluations, evaluation.id, item);
      FFTUNE_CHECK_ARG(evaluation.controller_id == record.id, item + ".controller_id",
                       "is " + std::to_string(evaluation.controller_id) + ", not the controller's id");
      require_member(references, evaluation.reference_id, item + ".reference_id", "reference");
      if (evaluation.trial_id) require_member(trials, *evaluation.trial_id, item + ".trial_id", "trial");
      if (evaluation.job_id) require_member(jobs, *evaluation.job_id, item + ".job_id", "job");
      checked(item, [&] {
        require_magnitude(evaluation.rms, "rms");
        require_magnitude(evaluation.max_abs, "max_abs");
      });
    }
  }
}

std::vector<std::pair<const char*, Id>> highest_ids(const AxisHistory& history) {
  std::vector<std::pair<const char*, Id>> result;
  const auto add = [&result](const char* table, Id id) {
    for (auto& [name, highest] : result) {
      if (std::string_view(name) == table) {
        highest = std::max(highest, id);
        return;
      }
    }
    result.emplace_back(table, id);
  };
  add("axes", history.axis.id);
  for (const ReferenceRecord& reference : history.references) add("references_", reference.id);
  for (const TrialRecord& trial : history.trials) add("trials", trial.id);
  for (const IlcSessionHistory& session : history.ilc_sessions) add("ilc_sessions", session.session.id);
  for (const JobHistory& job : history.jobs) add("jobs", job.job.id);
  for (const ControllerHistory& controller : history.controllers) {
    add("controllers", controller.controller.id);
    for (const ControllerEvaluationRecord& evaluation : controller.evaluations) {
      add("controller_evaluations", evaluation.id);
    }
  }
  for (const TuningSessionHistory& session : history.tuning_sessions) add("tuning_sessions", session.session.id);
  return result;
}

}  // namespace fftune::storage
