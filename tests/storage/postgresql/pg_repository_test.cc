// PostgresRepository: what only the PostgreSQL backend has — server sessions that can be lost,
// several daemons on one database, the server's clock for leases, row locks, URLs, SQLSTATEs.
// (Its behaviour as a Repository runs with SQLite's in tests/storage/*_test.cc.)
#include "storage/postgresql/pg_repository.h"

#include <pqxx/pqxx>

#include <algorithm>
#include <mutex>
#include <thread>

#include "storage/postgresql/pg_connection.h"
#include "storage/postgresql/pg_migrations.h"
#include "storage/postgresql/pg_url.h"
#include "tests/storage/backend_fixture.h"

namespace fftune::storage::testing {
namespace {

using postgresql::PostgresOptions;
using postgresql::PostgresRepository;

class Postgres : public PostgresTest {
 protected:
  std::unique_ptr<PostgresRepository> open(PostgresOptions options = {}) {
    if (!options.clock) options.clock = clock_.clock();
    return std::make_unique<PostgresRepository>(database_->url(), std::move(options));
  }
};

// --- Lost connections ---------------------------------------------------------------------------

TEST_F(Postgres, IdleConnectionsKilledByTheServerAreReplacedTransparently) {
  const auto repo = open();
  const Id axis = repo->create_axis(make_axis("before")).id;
  ASSERT_GE(database_->terminate_sessions(), 1);
  // The next calls find their connection dead, drop it and run on a fresh one: right answers,
  // each write stored exactly once.
  const std::optional<AxisRecord> read = repo->get_axis(axis);
  ASSERT_TRUE(read);
  EXPECT_EQ(read->name, "before");
  ASSERT_GE(database_->terminate_sessions(), 1);
  const Id second = repo->create_axis(make_axis("after")).id;
  EXPECT_EQ(database().count("axes"), 2);
  EXPECT_EQ(repo->get_axis(second)->name, "after");
}

TEST_F(Postgres, AllSessionsKilledAsByAServerRestartRecoverOnTheNextCall) {
  PostgresOptions options;
  options.max_connections = 4;
  const auto repo = open(options);
  // Open four connections at once, so that the pool holds four (now dead) idle ones.
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) threads.emplace_back([&] { repo->create_axis(make_axis("warm")); });
  for (std::thread& thread : threads) thread.join();
  ASSERT_GE(repo->open_connections(), 1);
  EXPECT_GE(database_->terminate_sessions(), 1);
  EXPECT_EQ(repo->list_axes({}).total, 4);
  EXPECT_LE(repo->open_connections(), 4);
  EXPECT_EQ(repo->create_job(make_job()).status, "queued");
}

TEST_F(Postgres, ASessionKilledWhileItWaitsInsideATransactionIsRetriedAndDecidesRightly) {
  const auto repo = open();
  const Id job = repo->create_job(make_job()).id;
  ASSERT_TRUE(repo->claim_next_job("w1", kLease));
  // Another session holds the job's row lock; the repository's cancel waits for it inside its
  // transaction, and is killed there.
  pqxx::connection holder(database_->url());
  pqxx::work lock(holder);
  lock.exec_params("SELECT 1 FROM jobs WHERE id = $1 FOR UPDATE", job);
  CancelOutcome outcome = CancelOutcome::kNotFound;
  std::exception_ptr failure;
  std::thread cancel([&] {
    try {
      outcome = repo->request_job_cancel(job);
    } catch (...) {
      failure = std::current_exception();
    }
  });
  // Wait until the cancel is blocked on the lock (a session of this test waiting on a Lock: the
  // holder holds it, the raw access runs the query), then kill that session.
  constexpr const char* kWaiters =
      "FROM pg_stat_activity WHERE wait_event_type = 'Lock' AND application_name = "
      "current_setting('application_name') AND pid <> pg_backend_pid()";
  bool waiting = false;
  for (int i = 0; i < 1000 && !waiting; ++i) {
    waiting = database().text(std::string("SELECT count(*) ") + kWaiters) != "0";
    if (!waiting) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_TRUE(waiting) << "the cancel never waited for the row lock";
  EXPECT_EQ(database().text(std::string("SELECT count(*) FROM (SELECT pg_terminate_backend(pid) ") + kWaiters + ") t"),
            "1");
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  lock.commit();  // release the row: the retried cancel goes through
  cancel.join();
  // The killed transaction had written nothing, so the call was run again on a fresh connection
  // (waiting for the row once more) and decided on the job as it then was.
  if (failure) {
    try {
      std::rethrow_exception(failure);
    } catch (const std::exception& error) {
      ADD_FAILURE() << "the lost connection was not retried: " << error.what();
    }
  }
  EXPECT_EQ(outcome, CancelOutcome::kRequested);
  EXPECT_TRUE(repo->get_job(job)->cancel_requested);
  EXPECT_EQ(repo->get_job(job)->status, "running");
}

TEST_F(Postgres, AnUnreachableServerIsUnavailableNamingTheUrlWithoutItsPassword) {
  PostgresOptions options;
  options.timeout = std::chrono::milliseconds(1000);
  try {
    PostgresRepository repo("postgresql://fftune:s3cret@127.0.0.1:1/nowhere", options);
    FAIL() << "no StorageError";
  } catch (const StorageError& error) {
    const std::string message = error.what();
    EXPECT_EQ(error.kind(), StorageError::Kind::kUnavailable) << message;
    EXPECT_NE(message.find("postgresql://fftune:***@127.0.0.1:1/nowhere"), std::string::npos) << message;
    EXPECT_EQ(message.find("s3cret"), std::string::npos) << message;
  }
}

TEST_F(Postgres, ARowLockHeldPastTheTimeoutIsUnavailableAndWritesNothing) {
  PostgresOptions options;
  options.timeout = std::chrono::milliseconds(200);
  const auto repo = open(options);
  const Id job = repo->create_job(make_job()).id;
  pqxx::connection holder(database_->url());
  pqxx::work lock(holder);
  lock.exec_params("SELECT 1 FROM jobs WHERE id = $1 FOR UPDATE", job);
  const auto start = std::chrono::steady_clock::now();
  EXPECT_STORAGE_ERROR(repo->request_job_cancel(job), StorageError::Kind::kUnavailable, "lock");
  EXPECT_GE(std::chrono::steady_clock::now() - start, std::chrono::milliseconds(190));
  lock.abort();
  EXPECT_EQ(repo->get_job(job)->status, "queued");
  // A claim never waits for a locked job: it skips it.
  pqxx::work again(holder);
  again.exec_params("SELECT 1 FROM jobs WHERE id = $1 FOR UPDATE", job);
  EXPECT_FALSE(repo->claim_next_job("w1", kLease));
  again.abort();
  EXPECT_EQ(repo->claim_next_job("w1", kLease)->id, job);
}

// --- Several daemons on one database ---------------------------------------------------------------

TEST_F(Postgres, TwoDaemonsClaimTwoHundredJobsConcurrentlyEachExactlyOnce) {
  constexpr int kJobs = 200;
  const auto daemon_a = open();
  const auto daemon_b = open();
  std::vector<Id> created;
  for (int i = 0; i < kJobs; ++i) created.push_back((i % 2 ? daemon_a : daemon_b)->create_job(make_job()).id);
  std::mutex mutex;
  std::vector<Id> claimed;
  std::atomic<int> failures{0};
  std::vector<std::thread> workers;
  for (int w = 0; w < 6; ++w) {
    Repository* daemon = w % 2 ? daemon_a.get() : daemon_b.get();
    workers.emplace_back([&, daemon, w] {
      const std::string name = std::string(w % 2 ? "a/" : "b/") + std::to_string(w);
      try {
        while (const std::optional<JobRecord> job = daemon->claim_next_job(name, kLease)) {
          daemon->finish_job(job->id, name, "succeeded", R"({"by":")" + name + "\"}", "", {});
          std::lock_guard guard(mutex);
          claimed.push_back(job->id);
        }
      } catch (const std::exception& error) {
        ++failures;
        ADD_FAILURE() << name << ": " << error.what();
      }
    });
  }
  for (std::thread& worker : workers) worker.join();
  EXPECT_EQ(failures, 0);
  std::sort(claimed.begin(), claimed.end());
  EXPECT_EQ(std::adjacent_find(claimed.begin(), claimed.end()), claimed.end()) << "a job was claimed twice";
  EXPECT_EQ(claimed, created);
  EXPECT_EQ(database().text("SELECT count(*) FROM jobs WHERE status = 'succeeded' AND attempts = 1"),
            std::to_string(kJobs));
}

TEST_F(Postgres, ADaemonThatDiesMidJobLosesItToAnotherAfterTheLease) {
  auto dying = open();
  const auto survivor = open();
  const Id job = survivor->create_job(make_job()).id;
  ASSERT_EQ(dying->claim_next_job("dying/0", kShortLease)->id, job);
  dying->update_job_progress(job, "dying/0", 0.3, "working");
  dying.reset();  // the process is gone: its sessions end, nobody renews the lease
  sleep_past(kShortLease);
  EXPECT_EQ(survivor->requeue_expired_jobs(3), 1);
  const std::optional<JobRecord> again = survivor->claim_next_job("survivor/0", kLease);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->id, job);
  EXPECT_EQ(again->attempts, 2);
  survivor->finish_job(job, "survivor/0", "succeeded", R"({"ok":true})", "", {});
  EXPECT_EQ(survivor->get_job(job)->status, "succeeded");
}

TEST_F(Postgres, TwoDaemonsReapingAtOnceTakeEachExpiredJobBackOnce) {
  const auto daemon_a = open();
  const auto daemon_b = open();
  for (int i = 0; i < 20; ++i) daemon_a->create_job(make_job());
  for (int i = 0; i < 20; ++i) ASSERT_TRUE(daemon_a->claim_next_job("gone/" + std::to_string(i), kShortLease));
  sleep_past(kShortLease);
  std::atomic<int> changed{0};
  std::thread a([&] { changed += daemon_a->requeue_expired_jobs(3); });
  std::thread b([&] { changed += daemon_b->requeue_expired_jobs(3); });
  a.join();
  b.join();
  EXPECT_EQ(changed, 20);
  EXPECT_EQ(database().text("SELECT count(*) FROM jobs WHERE status = 'queued' AND attempts = 1"), "20");
}

TEST_F(Postgres, TheLeaseRunsOnTheServersClock) {
  const auto repo = open();  // the repository's clock is the fixed test clock
  repo->create_job(make_job());
  const JobRecord claimed = *repo->claim_next_job("w1", std::chrono::seconds(30));
  const double seconds_left = std::stod(
      database().text("SELECT extract(epoch FROM lease_expires_at - clock_timestamp()) FROM jobs WHERE id = " +
                      std::to_string(claimed.id)));
  EXPECT_GT(seconds_left, 25.0);
  EXPECT_LE(seconds_left, 30.0);
  EXPECT_EQ(claimed.lease_expires_at,
            database().text("SELECT to_char(lease_expires_at AT TIME ZONE 'UTC', 'YYYY-MM-DD\"T\"HH24:MI:SS.MS\"Z\"') "
                            "FROM jobs WHERE id = " + std::to_string(claimed.id)));
  EXPECT_EQ(claimed.started_at.substr(0, 17), "2026-12-14T20:51:");  // the injected clock's
}

TEST_F(Postgres, MigratingConcurrentlyFromTwoDaemonsAppliesEachVersionOnce) {
  std::vector<std::unique_ptr<PostgresRepository>> daemons(3);
  std::vector<std::thread> threads;
  std::atomic<int> failures{0};
  for (auto& daemon : daemons) {
    threads.emplace_back([&] {
      try {
        daemon = open();
      } catch (const std::exception& error) {
        ++failures;
        ADD_FAILURE() << error.what();
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  EXPECT_EQ(failures, 0);
  EXPECT_EQ(database().text("SELECT count(*) FROM schema_migrations"),
            database().text("SELECT count(DISTINCT version) FROM schema_migrations"));
  EXPECT_EQ(database().count("schema_migrations"), daemons[0]->schema_version());
}

TEST_F(Postgres, AVersionFourDatabaseWithJobsMigratesToLeasesAndTokensKeepingThem) {
  // A database as a build before leases left it: migrations 1 to 4, a queued job and one left
  // running by a daemon that died.
  {
    postgresql::Connection connection(database_->url(), postgresql::SessionSettings{});
    postgresql::apply_migrations(connection, clock_.clock(), postgresql::postgresql_migrations().first(4));
  }
  database().exec(
      "INSERT INTO jobs (kind, params_json, status, created_at, created_by, updated_at) "
      "VALUES ('bode', '{}', 'queued', 't0', 'local', 't0');"
      "INSERT INTO jobs (kind, params_json, status, worker, attempts, started_at, created_at, created_by, "
      "updated_at) VALUES ('fit', '{}', 'running', 'fftuned-7/0', 1, 't1', 't1', 'local', 't1')");
  const auto repo = open();
  EXPECT_EQ(repo->schema_version(), postgresql::latest_postgresql_schema_version());
  EXPECT_EQ(repo->get_job(1)->status, "queued");
  EXPECT_EQ(repo->get_job(2)->lease_expires_at, "");
  EXPECT_EQ(repo->requeue_expired_jobs(3), 1);  // no lease: left by a build without leases
  EXPECT_EQ(repo->get_job(2)->status, "queued");
  EXPECT_EQ(repo->claim_next_job("new", kLease)->id, 1);
  EXPECT_EQ(repo->create_token(NewToken{"k1", "alice", "read", "aa", "bb", "", "admin"}).key_id, "k1");
}

// --- URLs and values -------------------------------------------------------------------------------

TEST_F(Postgres, OpenRepositoryTakesPostgresAndPostgresqlSchemes) {
  const std::string url = database_->url();
  ASSERT_TRUE(url.starts_with("postgresql://"));
  const std::unique_ptr<Repository> long_form = open_repository(url);
  const std::unique_ptr<Repository> short_form = open_repository("postgres://" + url.substr(13));
  EXPECT_EQ(long_form->backend(), "postgresql");
  EXPECT_EQ(short_form->backend(), "postgresql");
  const Id axis = long_form->create_axis(make_axis("x")).id;
  EXPECT_TRUE(short_form->get_axis(axis));
}

TEST_F(Postgres, NonFiniteAndExtremeNumbersRoundTripExactly) {
  const auto repo = open();
  NewAxis axis = make_axis("tiny");
  axis.sample_time_s = std::numeric_limits<double>::denorm_min();
  const Id tiny = repo->create_axis(axis).id;
  EXPECT_EQ(repo->get_axis(tiny)->sample_time_s, std::numeric_limits<double>::denorm_min());
  axis.sample_time_s = 0.1 + 0.2;
  const Id sum = repo->create_axis(axis).id;
  EXPECT_EQ(repo->get_axis(sum)->sample_time_s, 0.1 + 0.2);
  const Id reference = repo->create_reference(make_reference("r")).id;
  const Id controller = repo->create_controller(make_controller(tiny)).id;
  repo->add_controller_evaluation(make_evaluation(controller, reference, std::numeric_limits<double>::infinity()));
  EXPECT_EQ(*repo->get_controller(controller)->evaluated_rms, std::numeric_limits<double>::infinity());
}

TEST(PostgresUrl, RedactsPasswordsInTheAuthorityAndInParameters) {
  EXPECT_EQ(postgresql::redact_url("postgresql://u:pw@h:5432/db"), "postgresql://u:***@h:5432/db");
  EXPECT_EQ(postgresql::redact_url("postgres://u@h/db?password=pw&sslmode=require"),
            "postgres://u@h/db?password=***&sslmode=require");
  EXPECT_EQ(postgresql::redact_url("postgresql://u@/db?host=/run/pg"), "postgresql://u@/db?host=/run/pg");
}

TEST(PostgresUrl, DefaultParametersNeverOverrideTheUsers) {
  EXPECT_EQ(postgresql::with_default_parameter("postgresql://h/db", "connect_timeout", "5"),
            "postgresql://h/db?connect_timeout=5");
  EXPECT_EQ(postgresql::with_default_parameter("postgresql://h/db?host=/s", "connect_timeout", "5"),
            "postgresql://h/db?host=/s&connect_timeout=5");
  EXPECT_EQ(postgresql::with_default_parameter("postgresql://h/db?connect_timeout=9", "connect_timeout", "5"),
            "postgresql://h/db?connect_timeout=9");
  EXPECT_EQ(postgresql::with_default_parameter("postgresql://h/db?x_connect_timeout=9", "connect_timeout", "5"),
            "postgresql://h/db?x_connect_timeout=9&connect_timeout=5");
}

TEST(PostgresErrors, SqlStatesMapToTheRepositorysKinds) {
  using Kind = StorageError::Kind;
  EXPECT_EQ(postgresql::error_kind("23503"), Kind::kConflict);  // foreign_key_violation
  EXPECT_EQ(postgresql::error_kind("23505"), Kind::kConflict);  // unique_violation
  EXPECT_EQ(postgresql::error_kind("23514"), Kind::kConflict);  // check_violation
  EXPECT_EQ(postgresql::error_kind("53100"), Kind::kFull);      // disk_full
  EXPECT_EQ(postgresql::error_kind("08006"), Kind::kUnavailable);
  EXPECT_EQ(postgresql::error_kind("57P01"), Kind::kUnavailable);  // admin_shutdown
  EXPECT_EQ(postgresql::error_kind("55P03"), Kind::kUnavailable);  // lock_not_available
  EXPECT_EQ(postgresql::error_kind("53300"), Kind::kUnavailable);  // too_many_connections
  EXPECT_EQ(postgresql::error_kind("XX001"), Kind::kCorrupt);      // data_corrupted
  EXPECT_EQ(postgresql::error_kind("42P01"), Kind::kInternal);     // undefined_table
  EXPECT_EQ(postgresql::error_kind(""), Kind::kInternal);
}

}  // namespace
}  // namespace fftune::storage::testing
