#pragma once
/// @file
/// The export and import of an axis's history (Repository::export_axis, import_history) written
/// once for both backends, over a Store: a backend's reads and explicit-id inserts inside the
/// caller's transaction. A Store provides
///
///   std::optional<AxisRecord> find_axis(Id);
///   std::optional<ReferenceRecord> find_reference(Id);            // with signals
///   std::optional<TrialRecord> find_trial(Id);                    // with signals
///   std::optional<IlcSessionHistory> find_ilc_session(Id);
///   std::optional<JobHistory> find_job(Id);
///   std::optional<ControllerHistory> find_controller(Id);         // with evaluations
///   std::optional<ControllerEvaluationRecord> find_evaluation(Id);
///   std::optional<TuningSessionHistory> find_tuning_session(Id);
///   std::vector<Id> ids_on_axis(const char* table, Id axis_id);   // ascending
///   void insert_axis(const AxisRecord&);  … one insert_X per find_X, keeping ids and stamps
///   (insert_controller writes the controller and its signals, not its evaluations);
///   void advance_ids(const char* table, Id highest);  // later creates get ids above highest
///
/// Internal to storage.

#include <algorithm>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "storage/common/history_checks.h"
#include "storage/repository.h"

namespace fftune::storage {

/// Reads axis_id's history through store (in the caller's read transaction).
template <typename Store>
std::optional<AxisHistory> read_axis_history(Store& store, Id axis_id) {
  std::optional<AxisRecord> axis = store.find_axis(axis_id);
  if (!axis) return std::nullopt;
  AxisHistory history;
  history.axis = std::move(*axis);
  // Each id was listed in this snapshot, so each find answers.
  const auto each = [&store, axis_id](const char* table, auto find, auto& into) {
    for (const Id id : store.ids_on_axis(table, axis_id)) into.push_back(*find(id));
  };
  each("trials", [&store](Id id) { return store.find_trial(id); }, history.trials);
  each("ilc_sessions", [&store](Id id) { return store.find_ilc_session(id); }, history.ilc_sessions);
  each("jobs", [&store](Id id) { return store.find_job(id); }, history.jobs);
  each("controllers", [&store](Id id) { return store.find_controller(id); }, history.controllers);
  each("tuning_sessions", [&store](Id id) { return store.find_tuning_session(id); }, history.tuning_sessions);

  std::set<Id> trials;
  for (const TrialRecord& trial : history.trials) trials.insert(trial.id);
  std::set<Id> jobs;
  for (const JobHistory& job : history.jobs) jobs.insert(job.job.id);
  // The weak links that leave the history (a job or trial of another axis) are cut: the importer
  // could not tell the record they point at from another lab's record with the same id.
  const auto detach = [&history](std::optional<Id>& link, const std::set<Id>& inside, const char* record, Id id,
                                 const char* field) {
    if (link && inside.count(*link) == 0) {
      history.detached_links.push_back(DetachedLink{record, id, field, *link});
      link.reset();
    }
  };
  std::set<Id> references;
  for (const TrialRecord& trial : history.trials) {
    if (trial.reference_id) references.insert(*trial.reference_id);
  }
  for (const IlcSessionHistory& session : history.ilc_sessions) references.insert(session.session.reference_id);
  for (const TuningSessionHistory& session : history.tuning_sessions) {
    for (const TuningTaskRecord& task : session.tasks) references.insert(task.reference_id);
  }
  for (ControllerHistory& controller : history.controllers) {
    detach(controller.controller.job_id, jobs, "controller", controller.controller.id, "job_id");
    for (ControllerEvaluationRecord& evaluation : controller.evaluations) {
      references.insert(evaluation.reference_id);
      detach(evaluation.trial_id, trials, "controller evaluation", evaluation.id, "trial_id");
      detach(evaluation.job_id, jobs, "controller evaluation", evaluation.id, "job_id");
    }
  }
  for (const Id id : references) history.references.push_back(*store.find_reference(id));  // foreign keys
  return history;
}

namespace history_internal {

// Skips record if the target has it identical, refuses if it differs, else inserts it.
template <typename Record, typename Find, typename Insert>
bool import_record(const char* kind, Id id, const Record& record, Find find, Insert insert, ImportCount& count) {
  if (const std::optional<Record> existing = find(id)) {
    const std::string field = first_difference(*existing, record);
    if (!field.empty()) throw StorageError(StorageError::Kind::kConflict, history_conflict_message(kind, id, field));
    ++count.skipped;
    return false;
  }
  insert(record);
  ++count.inserted;
  return true;
}

// A record in the target whose weak link export_axis cut (history.detached_links) is compared as
// the exporter saw it: the link to the record it named in the source reads as null. Importing a
// file into its own source is then a no-op instead of a conflict.
class Reattached {
 public:
  explicit Reattached(const std::vector<DetachedLink>& links) : links_(links) {}

  void apply(ControllerEvaluationRecord& evaluation) const {
    cut("controller evaluation", evaluation.id, "trial_id", evaluation.trial_id);
    cut("controller evaluation", evaluation.id, "job_id", evaluation.job_id);
  }
  void apply(ControllerHistory& controller) const {
    cut("controller", controller.controller.id, "job_id", controller.controller.job_id);
    for (ControllerEvaluationRecord& evaluation : controller.evaluations) apply(evaluation);
  }

 private:
  void cut(const char* record, Id id, const char* field, std::optional<Id>& link) const {
    for (const DetachedLink& detached : links_) {
      if (link && detached.record == record && detached.id == id && detached.field == field &&
          detached.target_id == *link) {
        link.reset();
      }
    }
  }
  const std::vector<DetachedLink>& links_;
};

}  // namespace history_internal

/// Writes history through store (in the caller's write transaction), in dependency order: the
/// axis, references, trials, jobs, ILC sessions, tuning sessions, controllers (and evaluations).
/// Call require_importable_history first. @throws StorageError(kConflict) as import_history.
template <typename Store>
ImportOutcome write_axis_history(Store& store, const AxisHistory& history) {
  using history_internal::import_record;
  // First, so that a create running meanwhile (another daemon on PostgreSQL) gets an id above
  // every imported one instead of colliding with it.
  for (const auto& [table, highest] : highest_ids(history)) store.advance_ids(table, highest);
  ImportOutcome outcome;
  import_record("axis", history.axis.id, history.axis, [&](Id id) { return store.find_axis(id); },
                [&](const AxisRecord& r) { store.insert_axis(r); }, outcome.axes);
  for (const ReferenceRecord& reference : history.references) {
    import_record("reference", reference.id, reference, [&](Id id) { return store.find_reference(id); },
                  [&](const ReferenceRecord& r) { store.insert_reference(r); }, outcome.references);
  }
  for (const TrialRecord& trial : history.trials) {
    import_record("trial", trial.id, trial, [&](Id id) { return store.find_trial(id); },
                  [&](const TrialRecord& r) { store.insert_trial(r); }, outcome.trials);
  }
  for (const JobHistory& job : history.jobs) {
    import_record("job", job.job.id, job, [&](Id id) { return store.find_job(id); },
                  [&](const JobHistory& r) { store.insert_job(r); }, outcome.jobs);
  }
  for (const IlcSessionHistory& session : history.ilc_sessions) {
    import_record("ILC session", session.session.id, session, [&](Id id) { return store.find_ilc_session(id); },
                  [&](const IlcSessionHistory& r) { store.insert_ilc_session(r); }, outcome.ilc_sessions);
  }
  for (const TuningSessionHistory& session : history.tuning_sessions) {
    import_record("tuning session", session.session.id, session,
                  [&](Id id) { return store.find_tuning_session(id); },
                  [&](const TuningSessionHistory& r) { store.insert_tuning_session(r); }, outcome.tuning_sessions);
  }
  const history_internal::Reattached reattached(history.detached_links);
  const auto find_controller = [&](Id id) {
    std::optional<ControllerHistory> found = store.find_controller(id);
    if (found) reattached.apply(*found);
    return found;
  };
  const auto find_evaluation = [&](Id id) {
    std::optional<ControllerEvaluationRecord> found = store.find_evaluation(id);
    if (found) reattached.apply(*found);
    return found;
  };
  for (const ControllerHistory& controller : history.controllers) {
    const bool inserted = import_record(
        "controller", controller.controller.id, controller, find_controller,
        [&](const ControllerHistory& r) { store.insert_controller(r); }, outcome.controllers);
    if (!inserted) {  // identical, evaluations included
      outcome.controller_evaluations.skipped += static_cast<std::int64_t>(controller.evaluations.size());
      continue;
    }
    for (const ControllerEvaluationRecord& evaluation : controller.evaluations) {
      import_record("controller evaluation", evaluation.id, evaluation,
                    find_evaluation,
                    [&](const ControllerEvaluationRecord& r) { store.insert_evaluation(r); },
                    outcome.controller_evaluations);
    }
  }
  return outcome;
}

}  // namespace fftune::storage
