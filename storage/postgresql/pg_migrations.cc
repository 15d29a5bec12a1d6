#include "storage/postgresql/pg_migrations.h"

#include <pqxx/pqxx>

#include <array>
#include <stdexcept>

namespace fftune::storage::postgresql {

namespace {

// The PostgreSQL spelling of the SQLite schema, migration by migration (storage/sqlite/migrations.cc
// has the reasons behind each table). Differences, the same in every migration:
//  - ids are BIGINT GENERATED ALWAYS AS IDENTITY (never reused, like SQLite's AUTOINCREMENT; unlike
//    it, a sequence is not transactional: a write that fails after its row was inserted leaves a
//    gap in the ids);
//  - REAL is DOUBLE PRECISION, BLOB is BYTEA, the 0/1 flag is BOOLEAN;
//  - the stamps (created_at, updated_at, …) stay TEXT in the repository clock's ISO 8601 format,
//    COLLATE "C" so that the StampFilter's text comparison orders them in time whatever the
//    database's locale; only the job lease is a TIMESTAMPTZ of the server's clock;
//  - each list filter's index ends in id, (axis_id, id) for example: SQLite appends the rowid to
//    every index by itself, so that "WHERE axis_id = ? ORDER BY id DESC LIMIT n" needs no sort.

constexpr const char* kInitialSchema = R"sql(
CREATE TABLE axes (
  id              BIGINT GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  name            TEXT             NOT NULL,
  preset          TEXT             NOT NULL DEFAULT '',
  sample_time_s   DOUBLE PRECISION NOT NULL,
  inputs          INTEGER          NOT NULL,
  outputs         INTEGER          NOT NULL,
  structure       TEXT             NOT NULL,
  definition_json TEXT             NOT NULL,
  created_at      TEXT COLLATE "C" NOT NULL,
  created_by      TEXT             NOT NULL,
  updated_at      TEXT COLLATE "C" NOT NULL
);
CREATE INDEX axes_by_name ON axes(name, id);
CREATE INDEX axes_by_preset ON axes(preset, id);

CREATE TABLE references_ (
  id            BIGINT GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  name          TEXT             NOT NULL,
  kind          TEXT             NOT NULL,
  sample_time_s DOUBLE PRECISION NOT NULL,
  params_json   TEXT             NOT NULL,
  length        BIGINT           NOT NULL CHECK (length >= 0),
  channels      INTEGER          NOT NULL CHECK (channels >= 0),
  created_at    TEXT COLLATE "C" NOT NULL,
  created_by    TEXT             NOT NULL
);
CREATE INDEX references_by_kind ON references_(kind, id);

CREATE TABLE reference_signals (
  id            BIGINT GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  reference_id  BIGINT           NOT NULL REFERENCES references_(id) ON DELETE CASCADE,
  name          TEXT             NOT NULL,
  channels      INTEGER          NOT NULL CHECK (channels >= 1),
  length        BIGINT           NOT NULL CHECK (length >= 0),
  sample_time_s DOUBLE PRECISION NOT NULL,
  data          BYTEA            NOT NULL,
  UNIQUE (reference_id, name)
);

CREATE TABLE trials (
  id            BIGINT GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  axis_id       BIGINT           NOT NULL REFERENCES axes(id),
  reference_id  BIGINT           REFERENCES references_(id),
  source        TEXT             NOT NULL,
  applied_json  TEXT             NOT NULL,
  metrics_json  TEXT             NOT NULL,
  sample_time_s DOUBLE PRECISION NOT NULL,
  length        BIGINT           NOT NULL CHECK (length >= 0),
  created_at    TEXT COLLATE "C" NOT NULL,
  created_by    TEXT             NOT NULL
);
CREATE INDEX trials_by_axis ON trials(axis_id, id);
CREATE INDEX trials_by_reference ON trials(reference_id, id);
CREATE INDEX trials_by_source ON trials(source, id);

CREATE TABLE trial_signals (
  id            BIGINT GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  trial_id      BIGINT           NOT NULL REFERENCES trials(id) ON DELETE CASCADE,
  name          TEXT             NOT NULL,
  channels      INTEGER          NOT NULL CHECK (channels >= 1),
  length        BIGINT           NOT NULL CHECK (length >= 0),
  sample_time_s DOUBLE PRECISION NOT NULL,
  data          BYTEA            NOT NULL,
  UNIQUE (trial_id, name)
);
)sql";

constexpr const char* kIlcAndJobs = R"sql(
CREATE TABLE ilc_sessions (
  id            BIGINT GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  axis_id       BIGINT           NOT NULL REFERENCES axes(id),
  reference_id  BIGINT           NOT NULL REFERENCES references_(id),
  stage         TEXT             NOT NULL,
  algorithm     TEXT             NOT NULL,
  settings_json TEXT             NOT NULL,
  status        TEXT             NOT NULL,
  status_reason TEXT             NOT NULL DEFAULT '',
  iteration     INTEGER          NOT NULL DEFAULT 0 CHECK (iteration >= 0),
  created_at    TEXT COLLATE "C" NOT NULL,
  created_by    TEXT             NOT NULL,
  updated_at    TEXT COLLATE "C" NOT NULL
);
CREATE INDEX ilc_sessions_by_axis ON ilc_sessions(axis_id, id);
CREATE INDEX ilc_sessions_by_status ON ilc_sessions(status, id);

CREATE TABLE ilc_iterations (
  id           BIGINT GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  session_id   BIGINT           NOT NULL REFERENCES ilc_sessions(id) ON DELETE CASCADE,
  iteration    INTEGER          NOT NULL CHECK (iteration >= 0),
  trial_id     BIGINT           NOT NULL REFERENCES trials(id),
  metrics_json TEXT             NOT NULL,
  created_at   TEXT COLLATE "C" NOT NULL,
  UNIQUE (session_id, iteration)
);
CREATE INDEX ilc_iterations_by_trial ON ilc_iterations(trial_id);

CREATE TABLE ilc_signals (
  id            BIGINT GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  session_id    BIGINT           NOT NULL REFERENCES ilc_sessions(id) ON DELETE CASCADE,
  iteration     INTEGER          NOT NULL CHECK (iteration >= 0),
  channels      INTEGER          NOT NULL CHECK (channels >= 1),
  length        BIGINT           NOT NULL CHECK (length >= 0),
  sample_time_s DOUBLE PRECISION NOT NULL,
  data          BYTEA            NOT NULL,
  UNIQUE (session_id, iteration)
);

CREATE TABLE jobs (
  id               BIGINT GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  kind             TEXT             NOT NULL,
  params_json      TEXT             NOT NULL,
  axis_id          BIGINT           REFERENCES axes(id),
  status           TEXT             NOT NULL
                   CHECK (status IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
  progress         DOUBLE PRECISION NOT NULL DEFAULT 0 CHECK (progress >= 0 AND progress <= 1),
  message          TEXT             NOT NULL DEFAULT '',
  error            TEXT             NOT NULL DEFAULT '',
  result_json      TEXT             NOT NULL DEFAULT '{}',
  cancel_requested BOOLEAN          NOT NULL DEFAULT false,
  worker           TEXT             NOT NULL DEFAULT '',
  attempts         INTEGER          NOT NULL DEFAULT 0 CHECK (attempts >= 0),
  created_at       TEXT COLLATE "C" NOT NULL,
  created_by       TEXT             NOT NULL,
  started_at       TEXT COLLATE "C",
  finished_at      TEXT COLLATE "C",
  updated_at       TEXT COLLATE "C" NOT NULL
);
CREATE INDEX jobs_by_status ON jobs(status, id);
CREATE INDEX jobs_by_kind ON jobs(kind, id);
CREATE INDEX jobs_by_axis ON jobs(axis_id, id);

CREATE TABLE job_signals (
  id            BIGINT GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  job_id        BIGINT           NOT NULL REFERENCES jobs(id) ON DELETE CASCADE,
  name          TEXT             NOT NULL,
  channels      INTEGER          NOT NULL CHECK (channels >= 1),
  length        BIGINT           NOT NULL CHECK (length >= 0),
  sample_time_s DOUBLE PRECISION NOT NULL,
  data          BYTEA            NOT NULL,
  UNIQUE (job_id, name)
);
)sql";

constexpr const char* kControllers = R"sql(
CREATE TABLE controllers (
  id               BIGINT GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  axis_id          BIGINT           NOT NULL REFERENCES axes(id),
  kind             TEXT             NOT NULL,
  name             TEXT             NOT NULL,
  sample_time_s    DOUBLE PRECISION NOT NULL CHECK (sample_time_s > 0),
  definition_json  TEXT             NOT NULL,
  provenance_json  TEXT             NOT NULL,
  job_id           BIGINT           REFERENCES jobs(id) ON DELETE SET NULL,
  fit_error        DOUBLE PRECISION CHECK (fit_error IS NULL OR fit_error >= 0),
  evaluated_rms    DOUBLE PRECISION CHECK (evaluated_rms IS NULL OR evaluated_rms >= 0),
  evaluation_count INTEGER          NOT NULL DEFAULT 0 CHECK (evaluation_count >= 0),
  created_at       TEXT COLLATE "C" NOT NULL,
  created_by       TEXT             NOT NULL,
  CHECK ((evaluation_count = 0) = (evaluated_rms IS NULL))
);
CREATE INDEX controllers_by_axis ON controllers(axis_id, id);
CREATE INDEX controllers_by_kind ON controllers(kind, id);
CREATE INDEX controllers_by_job ON controllers(job_id, id);

CREATE TABLE controller_signals (
  id            BIGINT GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  controller_id BIGINT           NOT NULL REFERENCES controllers(id) ON DELETE CASCADE,
  name          TEXT             NOT NULL,
  channels      INTEGER          NOT NULL CHECK (channels >= 1),
  length        BIGINT           NOT NULL CHECK (length >= 0),
  sample_time_s DOUBLE PRECISION NOT NULL,
  data          BYTEA            NOT NULL,
  UNIQUE (controller_id, name)
);

CREATE TABLE controller_evaluations (
  id            BIGINT GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  controller_id BIGINT           NOT NULL REFERENCES controllers(id) ON DELETE CASCADE,
  reference_id  BIGINT           NOT NULL REFERENCES references_(id),
  trial_id      BIGINT           REFERENCES trials(id) ON DELETE SET NULL,
  job_id        BIGINT           REFERENCES jobs(id) ON DELETE SET NULL,
  rms           DOUBLE PRECISION NOT NULL CHECK (rms >= 0),
  max_abs       DOUBLE PRECISION NOT NULL CHECK (max_abs >= 0),
  metrics_json  TEXT             NOT NULL,
  created_at    TEXT COLLATE "C" NOT NULL
);
CREATE INDEX controller_evaluations_by_controller ON controller_evaluations(controller_id, id);
CREATE INDEX controller_evaluations_by_reference ON controller_evaluations(reference_id);
CREATE INDEX controller_evaluations_by_trial ON controller_evaluations(trial_id);
CREATE INDEX controller_evaluations_by_job ON controller_evaluations(job_id);
)sql";

constexpr const char* kTuningSessions = R"sql(
CREATE TABLE tuning_sessions (
  id            BIGINT GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  axis_id       BIGINT           NOT NULL REFERENCES axes(id),
  method        TEXT             NOT NULL CHECK (method IN ('iv', 'basis', 'mdi')),
  stage         TEXT             NOT NULL CHECK (stage IN ('sim', 'lab')),
  settings_json TEXT             NOT NULL,
  theta_json    TEXT             NOT NULL,
  status        TEXT             NOT NULL,
  status_reason TEXT             NOT NULL DEFAULT '',
  iteration     INTEGER          NOT NULL DEFAULT 0 CHECK (iteration >= 0),
  created_at    TEXT COLLATE "C" NOT NULL,
  created_by    TEXT             NOT NULL,
  updated_at    TEXT COLLATE "C" NOT NULL
);
CREATE INDEX tuning_sessions_by_axis ON tuning_sessions(axis_id, id);
CREATE INDEX tuning_sessions_by_status ON tuning_sessions(status, id);

CREATE TABLE tuning_tasks (
  id           BIGINT GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  session_id   BIGINT           NOT NULL REFERENCES tuning_sessions(id) ON DELETE CASCADE,
  iteration    INTEGER          NOT NULL CHECK (iteration >= 0),
  reference_id BIGINT           NOT NULL REFERENCES references_(id),
  trial_id     BIGINT           NOT NULL REFERENCES trials(id),
  theta_json   TEXT             NOT NULL,
  metrics_json TEXT             NOT NULL,
  created_at   TEXT COLLATE "C" NOT NULL,
  UNIQUE (session_id, iteration)
);
CREATE INDEX tuning_tasks_by_reference ON tuning_tasks(reference_id);
CREATE INDEX tuning_tasks_by_trial ON tuning_tasks(trial_id);
)sql";

// The lease is the database server's time (clock_timestamp() + lease), so that daemons on hosts
// whose clocks disagree still agree on when it runs out. NULL unless running.
constexpr const char* kJobLeases = R"sql(
ALTER TABLE jobs ADD COLUMN lease_expires_at TIMESTAMPTZ;
)sql";

constexpr const char* kTokens = R"sql(
CREATE TABLE tokens (
  id         BIGINT GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  key_id     TEXT             NOT NULL UNIQUE,
  user_name  TEXT             NOT NULL,
  role       TEXT             NOT NULL,
  salt_hex   TEXT             NOT NULL,
  hash_hex   TEXT             NOT NULL,
  created_at TEXT COLLATE "C" NOT NULL,
  created_by TEXT             NOT NULL,
  expires_at TEXT COLLATE "C",
  revoked_at TEXT COLLATE "C"
);
)sql";

// Same versions and descriptions as storage/sqlite/migrations.cc.
constexpr std::array kMigrations = {
    Migration{1, "axes, references, trials and their signals", kInitialSchema},
    Migration{2, "ILC sessions (iterations, learned signals) and the job queue (with result signals)", kIlcAndJobs},
    Migration{3, "candidate feedforward controllers, their signals and evaluations", kControllers},
    Migration{4, "tuning sessions and their tasks", kTuningSessions},
    Migration{5, "job leases (lease_expires_at) for several daemons on one queue", kJobLeases},
    Migration{6, "API tokens (salted hashes only)", kTokens},
};

// Every daemon of every fftune database on the server serializes its migrations on this key:
// migrations are rare and short.
constexpr const char* kLock = "SELECT pg_advisory_xact_lock(7261066000001)";

constexpr const char* kCreateMigrationTable =
    "CREATE TABLE IF NOT EXISTS schema_migrations (version INTEGER PRIMARY KEY, applied_at TEXT NOT NULL)";

void check_order(std::span<const Migration> migrations) {
  for (std::size_t i = 0; i < migrations.size(); ++i) {
    if (migrations[i].version != static_cast<int>(i) + 1) {
      throw std::invalid_argument("migration " + std::to_string(i) + " has version " +
                                  std::to_string(migrations[i].version) + ", expected " + std::to_string(i + 1));
    }
  }
}

int applied_version(pqxx::transaction_base& tx) {
  const pqxx::result table = tx.exec("SELECT to_regclass('schema_migrations') IS NOT NULL");
  if (table[0][0].c_str()[0] != 't') return 0;
  return tx.exec("SELECT coalesce(max(version), 0) FROM schema_migrations")[0][0].as<int>();
}

}  // namespace

std::span<const Migration> postgresql_migrations() { return kMigrations; }

int latest_postgresql_schema_version() { return kMigrations.back().version; }

int applied_schema_version(Connection& connection) {
  try {
    pqxx::read_transaction tx(connection.handle());
    return applied_version(tx);
  } catch (...) {
    rethrow_as_storage_error("read the schema version");
  }
}

MigrationResult apply_migrations(Connection& connection, const Clock& clock, std::span<const Migration> migrations) {
  check_order(migrations);
  MigrationResult result;
  const int known = migrations.empty() ? 0 : migrations.back().version;
  try {
    {
      pqxx::work tx(connection.handle());
      tx.exec(kLock);
      tx.exec(kCreateMigrationTable);
      result.from_version = applied_version(tx);
      tx.commit();
    }
    if (result.from_version > known) {
      throw StorageError(StorageError::Kind::kUnavailable,
                         "postgresql: the database is at schema version " + std::to_string(result.from_version) +
                             ", newer than this fftuned knows (" + std::to_string(known) + "); upgrade fftuned");
    }
    for (const Migration& migration : migrations) {
      pqxx::work tx(connection.handle());
      tx.exec(kLock);
      if (!tx.exec_params("SELECT 1 FROM schema_migrations WHERE version = $1", migration.version).empty()) {
        continue;  // applied before, or by another daemon meanwhile
      }
      try {
        tx.exec(migration.sql);
      } catch (...) {
        rethrow_as_storage_error("migration " + std::to_string(migration.version) + " (" + migration.description + ")");
      }
      tx.exec_params("INSERT INTO schema_migrations (version, applied_at) VALUES ($1, $2)", migration.version, clock());
      tx.commit();
    }
    pqxx::read_transaction tx(connection.handle());
    result.to_version = applied_version(tx);
  } catch (...) {
    rethrow_as_storage_error("migrate");
  }
  return result;
}

int migrate_postgresql(const std::string& url) {
  Connection connection(url, SessionSettings{});
  return apply_migrations(connection, system_clock_utc_iso8601).to_version;
}

}  // namespace fftune::storage::postgresql
