// PostgresRepository: references.
#include "storage/postgresql/pg_signal_table.h"
#include "storage/sql/record_rows.h"

namespace fftune::storage::postgresql {

namespace {

using sql::kReferenceColumns;

ReferenceRecord read_reference(const pqxx::row& row) { return sql::read_reference(PgRow{row}); }

}  // namespace

std::optional<ReferenceRecord> find_reference(Transaction& transaction, Id id, bool with_signals) {
  std::optional<ReferenceRecord> reference =
      find_by_id<ReferenceRecord>(transaction, "references_", kReferenceColumns, id, read_reference);
  if (reference && with_signals) reference->signals = load_signals(transaction, SignalOwner::kReference, id);
  return reference;
}

ReferenceRecord PostgresRepository::create_reference(const NewReference& reference) {
  require_uniform_shape(reference.signals);
  ReferenceRecord record;
  record.name = reference.name;
  record.kind = reference.kind;
  record.sample_time_s = reference.sample_time_s;
  record.params_json = reference.params_json;
  if (!reference.signals.empty()) {
    record.length = reference.signals.front().signal.length();
    record.channels = static_cast<int>(reference.signals.front().signal.channels());
  }
  record.id = write("create reference", [this, &record, &reference](Transaction& transaction) {
    record.stamp = Stamp{clock_(), reference.created_by};
    const Id id = returned_id(transaction.exec_params(
        "INSERT INTO references_ (name, kind, sample_time_s, params_json, length, channels, created_at, created_by) "
        "VALUES ($1, $2, $3, $4, $5, $6, $7, $8) RETURNING id",
        record.name, record.kind, float8_text(record.sample_time_s), record.params_json, record.length,
        record.channels, record.stamp.created_at, record.stamp.created_by));
    insert_signals(transaction, SignalOwner::kReference, id, reference.signals);
    return id;
  });
  record.signals = reference.signals;
  return record;
}

std::optional<ReferenceRecord> PostgresRepository::get_reference(Id id, bool with_signals) {
  return read("get reference", [id, with_signals](Transaction& transaction) -> std::optional<ReferenceRecord> {
    return find_reference(transaction, id, with_signals);
  });
}

Page<ReferenceRecord> PostgresRepository::list_references(const ReferenceQuery& query) {
  Filter filter;
  if (query.kind) filter.equals("kind", *query.kind);
  return read("list references", [&](Transaction& transaction) {
    return list_page<ReferenceRecord>(transaction, "references_", kReferenceColumns, filter, query.limit,
                                      query.offset, read_reference);
  });
}

}  // namespace fftune::storage::postgresql
