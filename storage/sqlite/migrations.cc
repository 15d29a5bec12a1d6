#include "storage/sqlite/migrations.h"

#include <array>
#include <stdexcept>

#include "storage/sqlite/database_file.h"

namespace fftune::storage::sqlite {

namespace {

// Migration 1: the records of the first API version (axes, references, trials and their signals).
// Ids use AUTOINCREMENT so that the id of a deleted record is never handed out again: an old URL
// must not start pointing at a different axis.
constexpr const char* kInitialSchema = R"sql(
CREATE TABLE axes (
  id              INTEGER PRIMARY KEY AUTOINCREMENT,
  name            TEXT    NOT NULL,
  preset          TEXT    NOT NULL DEFAULT '',
  sample_time_s   REAL    NOT NULL,
  inputs          INTEGER NOT NULL,
  outputs         INTEGER NOT NULL,
  structure       TEXT    NOT NULL,
  definition_json TEXT    NOT NULL,
  created_at      TEXT    NOT NULL,
  created_by      TEXT    NOT NULL,
  updated_at      TEXT    NOT NULL
);
CREATE INDEX axes_by_name ON axes(name);
CREATE INDEX axes_by_preset ON axes(preset);

CREATE TABLE references_ (
  id            INTEGER PRIMARY KEY AUTOINCREMENT,
  name          TEXT    NOT NULL,
  kind          TEXT    NOT NULL,
  sample_time_s REAL    NOT NULL,
  params_json   TEXT    NOT NULL,
  length        INTEGER NOT NULL CHECK (length >= 0),
  channels      INTEGER NOT NULL CHECK (channels >= 0),
  created_at    TEXT    NOT NULL,
  created_by    TEXT    NOT NULL
);
CREATE INDEX references_by_kind ON references_(kind);

CREATE TABLE reference_signals (
  id            INTEGER PRIMARY KEY,
  reference_id  INTEGER NOT NULL REFERENCES references_(id) ON DELETE CASCADE,
  name          TEXT    NOT NULL,
  channels      INTEGER NOT NULL CHECK (channels >= 1),
  length        INTEGER NOT NULL CHECK (length >= 0),
  sample_time_s REAL    NOT NULL,
  data          BLOB    NOT NULL,
  UNIQUE (reference_id, name)
);

CREATE TABLE trials (
  id            INTEGER PRIMARY KEY AUTOINCREMENT,
  axis_id       INTEGER NOT NULL REFERENCES axes(id),
  reference_id  INTEGER REFERENCES references_(id),
  source        TEXT    NOT NULL,
  applied_json  TEXT    NOT NULL,
  metrics_json  TEXT    NOT NULL,
  sample_time_s REAL    NOT NULL,
  length        INTEGER NOT NULL CHECK (length >= 0),
  created_at    TEXT    NOT NULL,
  created_by    TEXT    NOT NULL
);
CREATE INDEX trials_by_axis ON trials(axis_id);
CREATE INDEX trials_by_reference ON trials(reference_id);
CREATE INDEX trials_by_source ON trials(source);

CREATE TABLE trial_signals (
  id            INTEGER PRIMARY KEY,
  trial_id      INTEGER NOT NULL REFERENCES trials(id) ON DELETE CASCADE,
  name          TEXT    NOT NULL,
  channels      INTEGER NOT NULL CHECK (channels >= 1),
  length        INTEGER NOT NULL CHECK (length >= 0),
  sample_time_s REAL    NOT NULL,
  data          BLOB    NOT NULL,
  UNIQUE (trial_id, name)
);
)sql";

// Migration 2: ILC sessions (their iterations and learned signals) and the job queue (with the jobs'
// result signals). Signal tables keep the blob format of migration 1. ilc_iterations.trial_id and
// the axis_id columns have no ON DELETE action: delete_axis removes sessions, jobs and trials in
// that order, and a stray DELETE that skips the repository is refused.
constexpr const char* kIlcAndJobs = R"sql(
CREATE TABLE ilc_sessions (
  id            INTEGER PRIMARY KEY AUTOINCREMENT,
  axis_id       INTEGER NOT NULL REFERENCES axes(id),
  reference_id  INTEGER NOT NULL REFERENCES references_(id),
  stage         TEXT    NOT NULL,
  algorithm     TEXT    NOT NULL,
  settings_json TEXT    NOT NULL,
  status        TEXT    NOT NULL,
  status_reason TEXT    NOT NULL DEFAULT '',
  iteration     INTEGER NOT NULL DEFAULT 0 CHECK (iteration >= 0),
  created_at    TEXT    NOT NULL,
  created_by    TEXT    NOT NULL,
  updated_at    TEXT    NOT NULL
);
CREATE INDEX ilc_sessions_by_axis ON ilc_sessions(axis_id);
CREATE INDEX ilc_sessions_by_status ON ilc_sessions(status);

CREATE TABLE ilc_iterations (
  id           INTEGER PRIMARY KEY,
  session_id   INTEGER NOT NULL REFERENCES ilc_sessions(id) ON DELETE CASCADE,
  iteration    INTEGER NOT NULL CHECK (iteration >= 0),
  trial_id     INTEGER NOT NULL REFERENCES trials(id),
  metrics_json TEXT    NOT NULL,
  created_at   TEXT    NOT NULL,
  UNIQUE (session_id, iteration)
);
CREATE INDEX ilc_iterations_by_trial ON ilc_iterations(trial_id);

CREATE TABLE ilc_signals (
  id            INTEGER PRIMARY KEY,
  session_id    INTEGER NOT NULL REFERENCES ilc_sessions(id) ON DELETE CASCADE,
  iteration     INTEGER NOT NULL CHECK (iteration >= 0),
  channels      INTEGER NOT NULL CHECK (channels >= 1),
  length        INTEGER NOT NULL CHECK (length >= 0),
  sample_time_s REAL    NOT NULL,
  data          BLOB    NOT NULL,
  UNIQUE (session_id, iteration)
);

CREATE TABLE jobs (
  id               INTEGER PRIMARY KEY AUTOINCREMENT,
  kind             TEXT    NOT NULL,
  params_json      TEXT    NOT NULL,
  axis_id          INTEGER REFERENCES axes(id),
  status           TEXT    NOT NULL
                   CHECK (status IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
  progress         REAL    NOT NULL DEFAULT 0 CHECK (progress >= 0 AND progress <= 1),
  message          TEXT    NOT NULL DEFAULT '',
  error            TEXT    NOT NULL DEFAULT '',
  result_json      TEXT    NOT NULL DEFAULT '{}',
  cancel_requested INTEGER NOT NULL DEFAULT 0 CHECK (cancel_requested IN (0, 1)),
  worker           TEXT    NOT NULL DEFAULT '',
  attempts         INTEGER NOT NULL DEFAULT 0 CHECK (attempts >= 0),
  created_at       TEXT    NOT NULL,
  created_by       TEXT    NOT NULL,
  started_at       TEXT,
  finished_at      TEXT,
  updated_at       TEXT    NOT NULL
);
CREATE INDEX jobs_by_status ON jobs(status);
CREATE INDEX jobs_by_kind ON jobs(kind);
CREATE INDEX jobs_by_axis ON jobs(axis_id);

CREATE TABLE job_signals (
  id            INTEGER PRIMARY KEY,
  job_id        INTEGER NOT NULL REFERENCES jobs(id) ON DELETE CASCADE,
  name          TEXT    NOT NULL,
  channels      INTEGER NOT NULL CHECK (channels >= 1),
  length        INTEGER NOT NULL CHECK (length >= 0),
  sample_time_s REAL    NOT NULL,
  data          BLOB    NOT NULL,
  UNIQUE (job_id, name)
);
)sql";

// Migration 3: candidate feedforward controllers, their signals and their evaluations.
// controllers.axis_id has no ON DELETE action, like the other axis_id columns: delete_axis removes
// the axis's controllers first (their signals and evaluations go by ON DELETE CASCADE). The job
// that produced a controller, and the trial and job of an evaluation, may belong to another axis
// and be deleted with it: those links become NULL (ON DELETE SET NULL), the controller stays.
// evaluated_rms and evaluation_count summarize the evaluations (the newest one's rms, and how many)
// so that a list can be ordered by them; add_controller_evaluation keeps them in step.
constexpr const char* kControllers = R"sql(
CREATE TABLE controllers (
  id               INTEGER PRIMARY KEY AUTOINCREMENT,
  axis_id          INTEGER NOT NULL REFERENCES axes(id),
  kind             TEXT    NOT NULL,
  name             TEXT    NOT NULL,
  sample_time_s    REAL    NOT NULL CHECK (sample_time_s > 0),
  definition_json  TEXT    NOT NULL,
  provenance_json  TEXT    NOT NULL,
  job_id           INTEGER REFERENCES jobs(id) ON DELETE SET NULL,
  fit_error        REAL    CHECK (fit_error IS NULL OR fit_error >= 0),
  evaluated_rms    REAL    CHECK (evaluated_rms IS NULL OR evaluated_rms >= 0),
  evaluation_count INTEGER NOT NULL DEFAULT 0 CHECK (evaluation_count >= 0),
  created_at       TEXT    NOT NULL,
  created_by       TEXT    NOT NULL,
  CHECK ((evaluation_count = 0) = (evaluated_rms IS NULL))
);
CREATE INDEX controllers_by_axis ON controllers(axis_id);
CREATE INDEX controllers_by_kind ON controllers(kind);
CREATE INDEX controllers_by_job ON controllers(job_id);

CREATE TABLE controller_signals (
  id            INTEGER PRIMARY KEY,
  controller_id INTEGER NOT NULL REFERENCES controllers(id) ON DELETE CASCADE,
  name          TEXT    NOT NULL,
  channels      INTEGER NOT NULL CHECK (channels >= 1),
  length        INTEGER NOT NULL CHECK (length >= 0),
  sample_time_s REAL    NOT NULL,
  data          BLOB    NOT NULL,
  UNIQUE (controller_id, name)
);

CREATE TABLE controller_evaluations (
  id            INTEGER PRIMARY KEY AUTOINCREMENT,
  controller_id INTEGER NOT NULL REFERENCES controllers(id) ON DELETE CASCADE,
  reference_id  INTEGER NOT NULL REFERENCES references_(id),
  trial_id      INTEGER REFERENCES trials(id) ON DELETE SET NULL,
  job_id        INTEGER REFERENCES jobs(id) ON DELETE SET NULL,
  rms           REAL    NOT NULL CHECK (rms >= 0),
  max_abs       REAL    NOT NULL CHECK (max_abs >= 0),
  metrics_json  TEXT    NOT NULL,
  created_at    TEXT    NOT NULL
);
CREATE INDEX controller_evaluations_by_controller ON controller_evaluations(controller_id);
CREATE INDEX controller_evaluations_by_reference ON controller_evaluations(reference_id);
CREATE INDEX controller_evaluations_by_trial ON controller_evaluations(trial_id);
CREATE INDEX controller_evaluations_by_job ON controller_evaluations(job_id);
)sql";

// Migration 4: tuning sessions (task-by-task IV / polynomial-basis / MDI tuning) and their tasks.
// Like the other axis_id columns, tuning_sessions.axis_id has no ON DELETE action; nor have the
// tasks' trial_id and reference_id: delete_axis removes the axis's tuning sessions (their tasks go
// by ON DELETE CASCADE) before its trials, and record_tuning_step only links trials of the
// session's own axis. method and stage are closed sets (CHECK); status stays open text like the
// ILC sessions'. Each task row keeps the θ it ran with; the session keeps the θ for the next task.
constexpr const char* kTuningSessions = R"sql(
CREATE TABLE tuning_sessions (
  id            INTEGER PRIMARY KEY AUTOINCREMENT,
  axis_id       INTEGER NOT NULL REFERENCES axes(id),
  method        TEXT    NOT NULL CHECK (method IN ('iv', 'basis', 'mdi')),
  stage         TEXT    NOT NULL CHECK (stage IN ('sim', 'lab')),
  settings_json TEXT    NOT NULL,
  theta_json    TEXT    NOT NULL,
  status        TEXT    NOT NULL,
  status_reason TEXT    NOT NULL DEFAULT '',
  iteration     INTEGER NOT NULL DEFAULT 0 CHECK (iteration >= 0),
  created_at    TEXT    NOT NULL,
  created_by    TEXT    NOT NULL,
  updated_at    TEXT    NOT NULL
);
CREATE INDEX tuning_sessions_by_axis ON tuning_sessions(axis_id);
CREATE INDEX tuning_sessions_by_status ON tuning_sessions(status);

CREATE TABLE tuning_tasks (
  id           INTEGER PRIMARY KEY,
  session_id   INTEGER NOT NULL REFERENCES tuning_sessions(id) ON DELETE CASCADE,
  iteration    INTEGER NOT NULL CHECK (iteration >= 0),
  reference_id INTEGER NOT NULL REFERENCES references_(id),
  trial_id     INTEGER NOT NULL REFERENCES trials(id),
  theta_json   TEXT    NOT NULL,
  metrics_json TEXT    NOT NULL,
  created_at   TEXT    NOT NULL,
  UNIQUE (session_id, iteration)
);
CREATE INDEX tuning_tasks_by_reference ON tuning_tasks(reference_id);
CREATE INDEX tuning_tasks_by_trial ON tuning_tasks(trial_id);
)sql";

// Migration 5: job leases, so that several daemons can share one queue. A running job carries
// the time its worker's lease runs out (ISO 8601 UTC text of the system clock, comparable as
// text); NULL when not running. Jobs that were running when the database was migrated keep NULL,
// which requeue_expired_jobs treats as expired: they were left by a process without leases.
// requeue_expired_jobs finds the running jobs through jobs_by_status (migration 2); there are
// never more of them than workers.
constexpr const char* kJobLeases = R"sql(
ALTER TABLE jobs ADD COLUMN lease_expires_at TEXT;
)sql";

// Migration 6: API tokens. The server hashes the secret with a salt; only the salt and the hash
// are stored. key_id is the public part a request names the token by (UNIQUE, also its index).
// expires_at and revoked_at are NULL for "never" / "not revoked". user_name, not user: USER is a
// reserved word in PostgreSQL, and both backends keep one column name.
constexpr const char* kTokens = R"sql(
CREATE TABLE tokens (
  id         INTEGER PRIMARY KEY AUTOINCREMENT,
  key_id     TEXT    NOT NULL UNIQUE,
  user_name  TEXT    NOT NULL,
  role       TEXT    NOT NULL,
  salt_hex   TEXT    NOT NULL,
  hash_hex   TEXT    NOT NULL,
  created_at TEXT    NOT NULL,
  created_by TEXT    NOT NULL,
  expires_at TEXT,
  revoked_at TEXT
);
)sql";

constexpr std::array kMigrations = {
    Migration{1, "axes, references, trials and their signals", kInitialSchema},
    Migration{2, "ILC sessions (iterations, learned signals) and the job queue (with result signals)", kIlcAndJobs},
    Migration{3, "candidate feedforward controllers, their signals and evaluations", kControllers},
    Migration{4, "tuning sessions and their tasks", kTuningSessions},
    Migration{5, "job leases (lease_expires_at) for several daemons on one queue", kJobLeases},
    Migration{6, "API tokens (salted hashes only)", kTokens},
};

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

bool is_applied(Connection& connection, int version) {
  auto query = connection.prepare("SELECT 1 FROM schema_migrations WHERE version = ?");
  query->bind_int64(1, version);
  return query->step();
}

}  // namespace

std::span<const Migration> sqlite_migrations() { return kMigrations; }

int latest_sqlite_schema_version() { return kMigrations.back().version; }

int applied_schema_version(Connection& connection) {
  auto table = connection.prepare(
      "SELECT count(*) FROM sqlite_schema WHERE type = 'table' AND name = 'schema_migrations'");
  if (!table->step() || table->column_int64(0) == 0) return 0;
  auto query = connection.prepare("SELECT coalesce(max(version), 0) FROM schema_migrations");
  query->step();
  return static_cast<int>(query->column_int64(0));
}

MigrationResult apply_migrations(Connection& connection, const Clock& clock, std::span<const Migration> migrations) {
  check_order(migrations);
  {
    Transaction transaction(connection, Transaction::Mode::kWrite);
    connection.exec(kCreateMigrationTable);
    transaction.commit();
  }
  MigrationResult result;
  result.from_version = applied_schema_version(connection);
  const int known = migrations.empty() ? 0 : migrations.back().version;
  if (result.from_version > known) {
    throw StorageError(StorageError::Kind::kUnavailable,
                       "sqlite: the database is at schema version " + std::to_string(result.from_version) +
                           ", newer than this fftuned knows (" + std::to_string(known) + "); upgrade fftuned");
  }
  for (const Migration& migration : migrations) {
    Transaction transaction(connection, Transaction::Mode::kWrite);
    if (is_applied(connection, migration.version)) continue;  // another process was faster
    connection.exec(migration.sql);
    {
      auto record = connection.prepare("INSERT INTO schema_migrations (version, applied_at) VALUES (?, ?)");
      record->bind_int64(1, migration.version);
      record->bind_text(2, clock());
      record->run();
    }
    transaction.commit();
  }
  result.to_version = applied_schema_version(connection);
  return result;
}

int migrate_sqlite(const std::string& path) {
  const std::unique_ptr<Connection> connection = open_database_file(path, kDefaultBusyTimeout);
  return apply_migrations(*connection, system_clock_utc_iso8601).to_version;
}

}  // namespace fftune::storage::sqlite
