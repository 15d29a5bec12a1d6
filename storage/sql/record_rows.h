#pragma once
/// @file
/// References, trials and tokens as both backends store them: the column lists and the row
/// readers, written once (the statements that differ, such as PostgreSQL's ON CONFLICT for
/// tokens, stay with the backends). Rows are read through the backend's adapter, as in
/// controller_rows.h.
#include "storage/records.h"

namespace fftune::storage::sql {

inline constexpr const char* kReferenceColumns = "id, name, kind, sample_time_s, params_json, length, channels, created_at, created_by";

template <class Row>
ReferenceRecord read_reference(const Row& row) {
  ReferenceRecord reference;
  reference.id = row.int64(0);
  reference.name = row.text(1);
  reference.kind = row.text(2);
  reference.sample_time_s = row.real(3);
  reference.params_json = row.text(4);
  reference.length = row.int64(5);
  reference.channels = static_cast<int>(row.int64(6));
  reference.stamp.created_at = row.text(7);
  reference.stamp.created_by = row.text(8);
  return reference;
}

inline constexpr const char* kTrialColumns =
    "id, axis_id, reference_id, source, applied_json, metrics_json, sample_time_s, length, created_at, created_by";

template <class Row>
TrialRecord read_trial(const Row& row) {
  TrialRecord trial;
  trial.id = row.int64(0);
  trial.axis_id = row.int64(1);
  trial.reference_id = row.optional_int64(2);
  trial.source = row.text(3);
  trial.applied_json = row.text(4);
  trial.metrics_json = row.text(5);
  trial.sample_time_s = row.real(6);
  trial.length = row.int64(7);
  trial.stamp.created_at = row.text(8);
  trial.stamp.created_by = row.text(9);
  return trial;
}

inline constexpr const char* kTokenColumns = "id, key_id, user_name, role, salt_hex, hash_hex, created_at, created_by, expires_at, revoked_at";

template <class Row>
TokenRecord read_token(const Row& row) {
  TokenRecord token;
  token.id = row.int64(0);
  token.key_id = row.text(1);
  token.user = row.text(2);
  token.role = row.text(3);
  token.salt_hex = row.text(4);
  token.hash_hex = row.text(5);
  token.created_at = row.text(6);
  token.created_by = row.text(7);
  token.expires_at = row.text(8);  // NULL (never) → ""
  token.revoked_at = row.text(9);  // NULL (not revoked) → ""
  return token;
}

}  // namespace fftune::storage::sql
