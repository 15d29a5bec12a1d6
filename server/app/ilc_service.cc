#include "server/app/ilc_service.h"

#include "server/json/enum_names.h"

#include "core/common/error.h"
#include "server/http/problem.h"
#include "server/json/ilc_json.h"
#include "server/json/reference_json.h"
#include "server/json/trial_json.h"

namespace fftune::server {

LoadedSession load_session(App& app, std::int64_t id) {
  const auto record = app.repo.get_ilc_session(id);
  if (!record) throw ApiError::not_found("ILC session " + std::to_string(id) + " does not exist");
  AxisView axis = app.axes.get(app.repo, record->axis_id, app.limits);
  const auto reference = app.repo.get_reference(record->reference_id, true);
  if (!reference) throw ApiError::not_found("reference " + std::to_string(record->reference_id) + " of the session is gone");
  Reference ref = reference_from_record(*reference);
  const Json parameters = Json::parse(record->settings_json);
  IlcSettings settings = ilc_settings_from_json(parameters, axis.record.sample_time_s, ref.length());
  auto learner = std::make_unique<IlcLearner>(*axis.model, ref, settings, base_feedforward(app, parameters, axis, ref));
  const auto signal = app.repo.get_ilc_signal(id, record->iteration);
  if (!signal) throw std::runtime_error("ILC session " + std::to_string(id) + " lacks its signal of iteration " + std::to_string(record->iteration));
  std::vector<IlcIteration> history;
  for (const auto& it : app.repo.list_ilc_iterations(id)) history.push_back(ilc_iteration_from_record(it));
  learner->restore(*signal, std::move(history), ilc_status_from_string(record->status), record->status_reason);
  return {*record, std::move(axis), *reference, std::move(learner)};
}

StoredSession stored_session(App& app, std::int64_t id) {
  const auto record = app.repo.get_ilc_session(id);
  if (!record) throw ApiError::not_found("ILC session " + std::to_string(id) + " does not exist");
  AxisView axis = app.axes.get(app.repo, record->axis_id, app.limits);
  auto learned = app.repo.get_ilc_signal(id, record->iteration);
  if (!learned) throw std::runtime_error("ILC session " + std::to_string(id) + " lacks its signal of iteration " + std::to_string(record->iteration));
  return {*record, std::move(axis), *std::move(learned), app.repo.list_ilc_iterations(id)};
}

Signal issued_feedforward(App& app, const StoredSession& s) {
  const Json parameters = Json::parse(s.record.settings_json);
  if (!parameters.contains("base_controller_id")) return s.learned;
  const auto reference = app.repo.get_reference(s.record.reference_id, true);
  if (!reference) throw ApiError::not_found("reference " + std::to_string(s.record.reference_id) + " of the session is gone");
  const Signal base = base_feedforward(app, parameters, s.axis, reference_from_record(*reference));
  return Signal(base.samples() + s.learned.samples(), s.learned.sample_time_s());
}

std::vector<IlcIteration> history_of(const StoredSession& s) {
  std::vector<IlcIteration> history;
  for (const auto& it : s.iterations) history.push_back(ilc_iteration_from_record(it));
  return history;
}

Signal base_feedforward(App& app, const Json& parameters, const AxisView& axis, const Reference& reference) {
  if (!parameters.contains("base_controller_id")) return Signal::zeros(0, 1, axis.record.sample_time_s);
  const std::int64_t id = parameters.at("base_controller_id");
  const auto c = app.repo.get_controller(id);
  if (!c) throw ApiError::unprocessable("controller " + std::to_string(id) + " does not exist", "base_controller_id");
  if (c->axis_id != axis.record.id) {
    throw ApiError::bad_request("controller " + std::to_string(id) + " belongs to axis " + std::to_string(c->axis_id) + ", not this one",
                                "base_controller_id");
  }
  try {
    return load_controller(app, *c).feedforward(reference);
  } catch (const InvalidArgument& e) {
    throw ApiError::bad_request(e.reason(), "base_controller_id");
  }
}

TrialSignals trial_signals_of(const storage::NewTrial& trial, const AxisModel& axis) {
  const double T = trial.sample_time_s;
  const Eigen::Index N = trial.length;
  const int ff = axis.structure == FeedforwardStructure::kParallel ? axis.plant.inputs() : axis.plant.outputs();
  auto get = [&](const char* name, int channels) {
    for (const auto& s : trial.signals) {
      if (s.name == name) return s.signal;
    }
    return Signal::zeros(N, channels, T);
  };
  return {get("r", axis.plant.outputs()), get("y", axis.plant.outputs()), get("e", axis.plant.outputs()), get("u_ff", ff),
          get("u_fb", axis.plant.inputs())};
}

std::int64_t learn_from_trial(App& app, LoadedSession& s, const TrialSignals& signals, storage::NewTrial trial, bool may_converge) {
  if (s.learner->status() != IlcStatus::kWaitingForTrial) {
    throw ApiError::conflict("ILC session " + std::to_string(s.record.id) + " is " + s.record.status + ", not waiting for a trial");
  }
  const int iteration = s.learner->iteration();
  try {
    s.learner->submit(signals);
  } catch (const InvalidArgument& e) {
    throw ApiError::bad_request(e.reason(), e.field() == "trial" ? "signals" : e.field());
  }
  Json applied = Json::parse(trial.applied_json.empty() ? "{}" : trial.applied_json);
  applied["ilc_session_id"] = s.record.id;
  applied["iteration"] = iteration;
  trial.applied_json = dump(applied);
  if (trial.created_by.empty()) throw std::logic_error("learn_from_trial: the trial's created_by is not set");
  storage::IlcStep step;
  step.expected_iteration = iteration;
  step.metrics_json = dump(ilc_iteration_metrics(s.learner->history().back()));
  step.status = std::string(names::ilc_statuses().name(s.learner->status()));
  step.status_reason = s.learner->status_reason();
  if (!may_converge && s.learner->status() == IlcStatus::kConverged) {
    step.status = std::string(names::ilc_statuses().name(IlcStatus::kWaitingForTrial));
    step.status_reason = "not declared converged: the trial's applied feedforward differed from the one issued (accept_mismatch)";
  }
  // After a divergence the learner kept the last safe signal: that one is stored as the next.
  step.next_signal = s.learner->learned();
  step.trial = std::move(trial);
  const std::int64_t trial_id = app.repo.record_ilc_step(s.record.id, step);
  s.record.iteration = iteration + 1;
  s.record.status = step.status;
  s.record.status_reason = step.status_reason;
  return trial_id;
}

}  // namespace fftune::server
