#pragma once
/// @file
/// An axis's whole history as plain values: what Repository::export_axis reads in one snapshot and
/// Repository::import_history writes in one transaction, keeping every id and stamp
/// (docs/export-format.md; the file format itself lives in server/io/history_archive.h).
///
/// The history of axis A is: A itself; its trials (with signals), ILC sessions (with their
/// iterations and learned signals), jobs (axis_id = A, with their result signals), controllers
/// (with signals and evaluations) and tuning sessions (with their tasks); and every reference those
/// records name in a column (trials.reference_id, ilc_sessions.reference_id,
/// tuning_tasks.reference_id, controller_evaluations.reference_id). Tokens are not part of it.

#include <cstdint>
#include <string>
#include <vector>

#include "storage/records.h"

namespace fftune::storage {

/// The learned feedforward of one ILC iteration (a row of ilc_signals).
struct IlcSignalRecord {
  int iteration = 0;
  Signal signal = Signal::zeros(0, 1, 1.0);
};

/// An ILC session with everything that hangs off it.
struct IlcSessionHistory {
  IlcSessionRecord session;
  std::vector<IlcIterationRecord> iterations;  ///< ascending by iteration
  std::vector<IlcSignalRecord> signals;        ///< ascending by iteration
};

/// A job with its result signals (in insertion order).
struct JobHistory {
  JobRecord job;
  std::vector<NamedSignal> signals;
};

/// A controller with its signals (in insertion order) and evaluations (ascending by id).
struct ControllerHistory {
  ControllerRecord controller;
  std::vector<NamedSignal> signals;
  std::vector<ControllerEvaluationRecord> evaluations;
};

/// A tuning session with its tasks (ascending by iteration).
struct TuningSessionHistory {
  TuningSessionRecord session;
  std::vector<TuningTaskRecord> tasks;
};

/// A link of the history to a record outside it, which export_axis set to null. Only the weak
/// links (the columns with ON DELETE SET NULL) can point outside: a controller's job_id, an
/// evaluation's trial_id and job_id, when that job or trial belongs to another axis (or to none).
struct DetachedLink {
  std::string record;  ///< "controller" | "controller evaluation"
  Id id = 0;           ///< the record's id
  std::string field;   ///< "job_id" | "trial_id"
  Id target_id = 0;    ///< the id it pointed at in the source
};

/// Everything of one axis. Every list is ascending by id (references too); trials carry their
/// signals, references theirs.
struct AxisHistory {
  AxisRecord axis;
  std::vector<ReferenceRecord> references;
  std::vector<TrialRecord> trials;
  std::vector<IlcSessionHistory> ilc_sessions;
  std::vector<JobHistory> jobs;
  std::vector<ControllerHistory> controllers;
  std::vector<TuningSessionHistory> tuning_sessions;
  /// Weak links export_axis cut (see DetachedLink). import_history writes them as null, and
  /// compares a target record whose link still names the listed record as if it were null (so a
  /// history imports into its own source as a no-op).
  std::vector<DetachedLink> detached_links;
};

/// How many records of one kind an import wrote, and how many it found already there, identical.
struct ImportCount {
  std::int64_t inserted = 0;
  std::int64_t skipped = 0;
};

/// What import_history did, per kind of record.
struct ImportOutcome {
  ImportCount axes;
  ImportCount references;
  ImportCount trials;
  ImportCount ilc_sessions;
  ImportCount jobs;
  ImportCount controllers;
  ImportCount controller_evaluations;
  ImportCount tuning_sessions;
};

}  // namespace fftune::storage
