// SqliteRepository: references.
#include "storage/sqlite/signal_table.h"
#include "storage/sqlite/sqlite_repository_internal.h"
#include "storage/sql/record_rows.h"

namespace fftune::storage::sqlite {

namespace {

using sql::kReferenceColumns;

ReferenceRecord read_reference(const Statement& row) { return sql::read_reference(StatementRow{row}); }

}  // namespace

std::optional<ReferenceRecord> find_reference(Connection& connection, Id id, bool with_signals) {
  std::optional<ReferenceRecord> reference;
  {
    auto select = connection.prepare(std::string("SELECT ") + kReferenceColumns + " FROM references_ WHERE id = ?");
    select->bind_int64(1, id);
    if (!select->step()) return std::nullopt;
    reference = read_reference(*select);
  }
  if (with_signals) reference->signals = load_signals(connection, SignalOwner::kReference, id);
  return reference;
}

ReferenceRecord SqliteRepository::create_reference(const NewReference& reference) {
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
  record.id = write([this, &record, &reference](Connection& connection) {
    record.stamp = Stamp{clock_(), reference.created_by};
    {
      auto insert = connection.prepare(
          "INSERT INTO references_ (name, kind, sample_time_s, params_json, length, channels, created_at, created_by) "
          "VALUES (?, ?, ?, ?, ?, ?, ?, ?)");
      insert->bind_text(1, record.name);
      insert->bind_text(2, record.kind);
      insert->bind_double(3, record.sample_time_s);
      insert->bind_text(4, record.params_json);
      insert->bind_int64(5, record.length);
      insert->bind_int64(6, record.channels);
      insert->bind_text(7, record.stamp.created_at);
      insert->bind_text(8, record.stamp.created_by);
      insert->run();
    }
    const Id id = connection.last_insert_rowid();
    insert_signals(connection, SignalOwner::kReference, id, reference.signals);
    return id;
  });
  record.signals = reference.signals;
  return record;
}

std::optional<ReferenceRecord> SqliteRepository::get_reference(Id id, bool with_signals) {
  return read([id, with_signals](Connection& connection) { return find_reference(connection, id, with_signals); });
}

Page<ReferenceRecord> SqliteRepository::list_references(const ReferenceQuery& query) {
  Filter filter;
  if (query.kind) filter.add("kind = ?", *query.kind);
  return read([&](Connection& connection) {
    return list_page<ReferenceRecord>(connection, "references_", kReferenceColumns, filter, query.limit, query.offset,
                                      read_reference);
  });
}

}  // namespace fftune::storage::sqlite
