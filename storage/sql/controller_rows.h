#pragma once
/// @file
/// The controllers and their evaluations as both backends store them: the column lists, the row
/// readers, the ORDER BY of each ControllerOrder and the INSERT statements, written once. A row
/// is read through the backend's adapter (sqlite::StatementRow, postgresql::PgRow): any type
/// with int64, real, text, optional_int64 and optional_real by column index.
#include "storage/records.h"
#include "storage/repository.h"
#include "storage/sql/dialect.h"

namespace fftune::storage::sql {

inline constexpr const char* kControllerColumns =
    "id, axis_id, kind, name, sample_time_s, definition_json, provenance_json, job_id, fit_error, evaluated_rms, "
    "evaluation_count, created_at, created_by";

inline constexpr const char* kEvaluationColumns = "id, controller_id, reference_id, trial_id, job_id, rms, max_abs, metrics_json, created_at";

/// Placeholders in order: axis_id, kind, name, sample_time_s, definition_json, provenance_json,
/// job_id, fit_error, created_at, created_by.
inline constexpr const char* kInsertController =
    "INSERT INTO controllers (axis_id, kind, name, sample_time_s, definition_json, provenance_json, job_id, "
    "fit_error, created_at, created_by) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)";

/// Placeholders in order: controller_id, reference_id, trial_id, job_id, rms, max_abs,
/// metrics_json, created_at.
inline constexpr const char* kInsertEvaluation =
    "INSERT INTO controller_evaluations (controller_id, reference_id, trial_id, job_id, rms, max_abs, "
    "metrics_json, created_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?)";

/// The newest evaluation's rms becomes the controller's: rms, controller id.
inline constexpr const char* kUpdateEvaluatedRms = "UPDATE controllers SET evaluated_rms = ?, evaluation_count = evaluation_count + 1 WHERE id = ?";

/// Every evaluation of a controller, oldest first: controller id.
inline constexpr const char* kEvaluationsOfController = "FROM controller_evaluations WHERE controller_id = ? ORDER BY id";

/// The newest `limit` evaluations of an axis's controllers, oldest first: axis id, limit.
inline constexpr const char* kEvaluationsOfAxis =
    "FROM (SELECT e.* FROM controller_evaluations e JOIN controllers c ON c.id = e.controller_id"
    " WHERE c.axis_id = ? ORDER BY e.id DESC LIMIT ?) AS newest ORDER BY id";

template <class Row>
ControllerRecord read_controller(const Row& row) {
  ControllerRecord controller;
  controller.id = row.int64(0);
  controller.axis_id = row.int64(1);
  controller.kind = row.text(2);
  controller.name = row.text(3);
  controller.sample_time_s = row.real(4);
  controller.definition_json = row.text(5);
  controller.provenance_json = row.text(6);
  controller.job_id = row.optional_int64(7);
  controller.fit_error = row.optional_real(8);
  controller.evaluated_rms = row.optional_real(9);
  controller.evaluation_count = static_cast<int>(row.int64(10));
  controller.stamp.created_at = row.text(11);
  controller.stamp.created_by = row.text(12);
  return controller;
}

template <class Row>
ControllerEvaluationRecord read_evaluation(const Row& row) {
  ControllerEvaluationRecord evaluation;
  evaluation.id = row.int64(0);
  evaluation.controller_id = row.int64(1);
  evaluation.reference_id = row.int64(2);
  evaluation.trial_id = row.optional_int64(3);
  evaluation.job_id = row.optional_int64(4);
  evaluation.rms = row.real(5);
  evaluation.max_abs = row.real(6);
  evaluation.metrics_json = row.text(7);
  evaluation.created_at = row.text(8);
  return evaluation;
}

/// ORDER BY of list_controllers (constants). "x IS NULL" sorts the rows without a value last
/// (false < true in both); id DESC breaks ties so that pages never overlap.
inline const char* controller_order(ControllerOrder order) {
  switch (order) {
    case ControllerOrder::kFitError:
      return "fit_error IS NULL, fit_error, id DESC";
    case ControllerOrder::kEvaluatedRms:
      return "evaluated_rms IS NULL, evaluated_rms, id DESC";
    case ControllerOrder::kNewest:
      break;
  }
  return kNewestFirst;
}

}  // namespace fftune::storage::sql
