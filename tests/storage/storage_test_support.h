#pragma once
// Shared helpers of the storage tests: a fresh temporary directory per test, a fixed clock, a raw
// sqlite3 handle to look at (or damage) the file behind the repository, and signal builders.

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <Eigen/Core>
#include <atomic>
#include <chrono>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "storage/sqlite/sqlite_repository.h"

namespace fftune::storage::testing {

/// A directory created under ::testing::TempDir() and removed with everything in it.
class TempDir {
 public:
  TempDir() {
    std::string pattern = (std::filesystem::path(::testing::TempDir()) / "fftune-storage-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed for " + pattern);
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// "2026-12-14T20:51:02.000Z", then .001, .002, … — one tick per call, thread-safe.
class FixedClock {
 public:
  Clock clock() {
    return [counter = counter_] {
      const int tick = counter->fetch_add(1);
      char text[32];
      std::snprintf(text, sizeof text, "2026-12-14T20:51:%02d.%03dZ", 2 + tick / 1000, tick % 1000);
      return std::string(text);
    };
  }
  /// The time the n-th call returned (0-based).
  static std::string at(int tick) {
    char text[32];
    std::snprintf(text, sizeof text, "2026-12-14T20:51:%02d.%03dZ", 2 + tick / 1000, tick % 1000);
    return text;
  }

 private:
  std::shared_ptr<std::atomic<int>> counter_ = std::make_shared<std::atomic<int>>(0);
};

/// A plain sqlite3 connection to the same file, outside the repository (no foreign keys).
class RawDb {
 public:
  explicit RawDb(const std::filesystem::path& path) {
    if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE, nullptr) != SQLITE_OK) {
      throw std::runtime_error("cannot open " + path.string());
    }
    sqlite3_busy_timeout(db_, 5000);
  }
  ~RawDb() { sqlite3_close_v2(db_); }
  RawDb(const RawDb&) = delete;
  RawDb& operator=(const RawDb&) = delete;
  sqlite3* handle() const { return db_; }

  void exec(const std::string& sql) {
    char* error = nullptr;
    if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
      std::string message = error != nullptr ? error : "?";
      sqlite3_free(error);
      throw std::runtime_error("raw exec failed: " + message + " in " + sql);
    }
  }
  /// The first column of the first row as text ("" if no row or NULL).
  std::string text(const std::string& sql) {
    sqlite3_stmt* statement = nullptr;
    if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &statement, nullptr) != SQLITE_OK) {
      throw std::runtime_error(std::string("raw prepare failed: ") + sqlite3_errmsg(db_));
    }
    std::string result;
    if (sqlite3_step(statement) == SQLITE_ROW && sqlite3_column_text(statement, 0) != nullptr) {
      result = reinterpret_cast<const char*>(sqlite3_column_text(statement, 0));
    }
    sqlite3_finalize(statement);
    return result;
  }
  std::int64_t count(const std::string& table) { return std::stoll(text("SELECT count(*) FROM " + table)); }

 private:
  sqlite3* db_ = nullptr;
};

/// Random finite doubles over the whole binary64 range: random bit patterns (so every exponent,
/// denormals and both signs occur), NaN and infinities skipped. Seeded.
inline std::vector<double> random_finite_doubles(std::size_t count, std::uint64_t seed) {
  std::mt19937_64 bits(seed);
  std::vector<double> values;
  values.reserve(count);
  while (values.size() < count) {
    const double value = std::bit_cast<double>(bits());
    if (std::isfinite(value)) values.push_back(value);
  }
  return values;
}

/// Values that a text round trip or a careless copy would damage.
inline std::vector<double> awkward_doubles() {
  return {-0.0,
          0.0,
          std::numeric_limits<double>::denorm_min(),
          -std::numeric_limits<double>::denorm_min(),
          std::bit_cast<double>(std::uint64_t{0x000FFFFFFFFFFFFF}),  // largest denormal
          std::numeric_limits<double>::min(),
          std::numeric_limits<double>::max(),
          std::numeric_limits<double>::lowest(),
          std::numeric_limits<double>::epsilon(),
          1e-300,
          -1e300,
          0.1,
          1.0 / 3.0,
          std::nextafter(1.0, 2.0)};
}

/// rows × cols of random finite doubles, the awkward values first.
inline Signal random_signal(Eigen::Index rows, Eigen::Index cols, std::uint64_t seed, double sample_time_s = 2e-4) {
  Eigen::MatrixXd samples(rows, cols);
  const std::vector<double> random = random_finite_doubles(static_cast<std::size_t>(samples.size()), seed);
  if (!random.empty()) std::memcpy(samples.data(), random.data(), random.size() * sizeof(double));
  const std::vector<double> awkward = awkward_doubles();
  for (std::size_t i = 0; i < awkward.size() && static_cast<Eigen::Index>(i) < samples.size(); ++i) {
    samples.data()[i] = awkward[i];
  }
  return Signal(std::move(samples), sample_time_s);
}

/// True if both signals have the same shape, the same sample-time bits and the same sample bytes.
inline ::testing::AssertionResult bit_exact(const Signal& expected, const Signal& actual) {
  if (expected.length() != actual.length() || expected.channels() != actual.channels()) {
    return ::testing::AssertionFailure() << "shape " << actual.length() << "x" << actual.channels() << ", expected "
                                         << expected.length() << "x" << expected.channels();
  }
  if (std::bit_cast<std::uint64_t>(expected.sample_time_s()) != std::bit_cast<std::uint64_t>(actual.sample_time_s())) {
    return ::testing::AssertionFailure() << "sample time " << actual.sample_time_s() << ", expected "
                                         << expected.sample_time_s();
  }
  const auto bytes = static_cast<std::size_t>(expected.samples().size()) * sizeof(double);
  if (bytes > 0 && std::memcmp(expected.samples().data(), actual.samples().data(), bytes) != 0) {
    return ::testing::AssertionFailure() << "sample bytes differ";
  }
  return ::testing::AssertionSuccess();
}

inline NewAxis make_axis(const std::string& name, const std::string& preset = "") {
  NewAxis axis;
  axis.name = name;
  axis.preset = preset;
  axis.sample_time_s = 2e-4;
  axis.inputs = 1;
  axis.outputs = 1;
  axis.structure = "parallel";
  axis.definition_json = R"({"plant":{"type":"tf","num":[1],"den":[1,-1]}})";
  axis.created_by = "local";
  return axis;
}

inline NewReference make_reference(const std::string& name, const std::string& kind = "fourth_order",
                                   Eigen::Index length = 64, Eigen::Index channels = 1) {
  NewReference reference;
  reference.name = name;
  reference.kind = kind;
  reference.sample_time_s = 2e-4;
  reference.params_json = R"({"distance":0.01})";
  std::uint64_t seed = 11;
  for (const char* signal : {"position", "velocity", "acceleration", "jerk", "snap"}) {
    reference.signals.push_back({signal, random_signal(length, channels, seed++)});
  }
  reference.created_by = "local";
  return reference;
}

/// A trial with signals "e" (1 channel) and "u_ff" (2 channels) unless told otherwise.
inline NewTrial make_trial(Id axis_id, std::optional<Id> reference_id, const std::string& source = "sim",
                           Eigen::Index length = 32) {
  NewTrial trial;
  trial.axis_id = axis_id;
  trial.reference_id = reference_id;
  trial.source = source;
  trial.applied_json = R"({"controller_id":null})";
  trial.metrics_json = R"({"rms":[1e-6],"max":[3e-6],"two_norm":[1e-5]})";
  trial.sample_time_s = 2e-4;
  trial.length = length;
  trial.signals.push_back({"e", random_signal(length, 1, 21)});
  trial.signals.push_back({"u_ff", random_signal(length, 2, 22)});
  trial.created_by = "local";
  return trial;
}

/// An ILC session on axis/reference whose ILC signal 0 is a random length × channels signal.
inline NewIlcSession make_ilc_session(Id axis_id, Id reference_id, Eigen::Index length = 32,
                                      Eigen::Index channels = 1) {
  NewIlcSession session;
  session.axis_id = axis_id;
  session.reference_id = reference_id;
  session.stage = "sim";
  session.algorithm = "model_inversion";
  session.settings_json = R"({"learning_gain":0.5,"q_filter":{"type":"gaussian","bandwidth_hz":400}})";
  session.status = "waiting_for_trial";
  session.initial_signal = random_signal(length, channels, 31);
  session.created_by = "local";
  return session;
}

/// The learning step from iteration `expected`: a trial (make_trial) on axis/reference, metrics,
/// a random next signal (seeded by the iteration) and status "running".
inline IlcStep make_ilc_step(Id axis_id, Id reference_id, int expected, Eigen::Index length = 32,
                             Eigen::Index channels = 1) {
  IlcStep step;
  step.expected_iteration = expected;
  step.trial = make_trial(axis_id, reference_id, "sim", length);
  step.trial.applied_json = R"({"ilc_iteration":)" + std::to_string(expected) + "}";
  step.metrics_json = R"({"rms":[1e-6],"max":[2e-6],"feedforward_max":[0.3]})";
  step.next_signal = random_signal(length, channels, 40 + static_cast<std::uint64_t>(expected));
  step.status = "running";
  step.status_reason = "iteration " + std::to_string(expected) + " learned";
  return step;
}

/// A job lease that never runs out during a test.
inline constexpr std::chrono::milliseconds kLease{60000};
/// A lease short enough to expire by sleeping (kShortLease, then sleep_past(kShortLease)).
inline constexpr std::chrono::milliseconds kShortLease{50};
/// Sleeps until a lease of this length taken before the call has surely run out (lease time is
/// the wall clock, whatever the repository's injected clock says).
inline void sleep_past(std::chrono::milliseconds lease) { std::this_thread::sleep_for(lease + std::chrono::milliseconds(30)); }

inline NewJob make_job(const std::string& kind = "simulate", std::optional<Id> axis_id = std::nullopt) {
  NewJob job;
  job.kind = kind;
  job.params_json = R"({"duration_s":0.5})";
  job.axis_id = axis_id;
  job.created_by = "local";
  return job;
}

/// A "basis" controller on axis with a fit error, no job and no signals unless told otherwise.
inline NewController make_controller(Id axis_id, const std::string& kind = "basis",
                                     std::optional<double> fit_error = 2.5e-7,
                                     std::optional<Id> job_id = std::nullopt) {
  NewController controller;
  controller.axis_id = axis_id;
  controller.kind = kind;
  controller.name = kind + " fit";
  controller.sample_time_s = 2e-4;
  controller.definition_json = R"({"basis":["acceleration","jerk","snap"],"theta":[1.2e-3,4.5e-7,-3e-11]})";
  controller.provenance_json = R"({"trial_ids":[3,4],"reference_id":1})";
  controller.job_id = job_id;
  controller.fit_error = fit_error;
  controller.created_by = "local";
  return controller;
}

/// An evaluation of controller on reference with the given rms (max_abs = 3 rms).
inline NewControllerEvaluation make_evaluation(Id controller_id, Id reference_id, double rms = 1e-6,
                                               std::optional<Id> trial_id = std::nullopt,
                                               std::optional<Id> job_id = std::nullopt) {
  NewControllerEvaluation evaluation;
  evaluation.controller_id = controller_id;
  evaluation.reference_id = reference_id;
  evaluation.trial_id = trial_id;
  evaluation.job_id = job_id;
  evaluation.rms = rms;
  evaluation.max_abs = 3 * rms;
  evaluation.metrics_json = R"({"rms":[)" + std::to_string(rms) + R"(],"max":[0]})";
  return evaluation;
}

/// A tuning session on axis, waiting for its first trial, with θ = 0 (three parameters).
inline NewTuningSession make_tuning_session(Id axis_id, const std::string& method = "iv",
                                            const std::string& stage = "sim") {
  NewTuningSession session;
  session.axis_id = axis_id;
  session.method = method;
  session.stage = stage;
  session.settings_json = R"({"terms":["acceleration","jerk","snap"],"max_tasks":8,"divergence_growth":4})";
  session.theta_json = "[0,0,0]";
  session.status = "waiting_for_trial";
  session.created_by = "local";
  return session;
}

/// θ of task j as the steps of make_tuning_step write it: distinct per task, with digits a text
/// round trip of a double would lose.
inline std::string tuning_theta(int task) {
  return "[" + std::to_string(task) + ".000000000000001e-3,1e-300,-" + std::to_string(task) + "]";
}

/// The tuning step from iteration `expected`: a trial on axis/reference (make_trial's, with signals
/// seeded by the iteration), the task's θ (tuning_theta(expected)), metrics, the next θ
/// (tuning_theta(expected + 1)) and status "running".
inline TuningStep make_tuning_step(Id axis_id, std::optional<Id> reference_id, int expected,
                                   Eigen::Index length = 32) {
  TuningStep step;
  step.expected_iteration = expected;
  step.trial = make_trial(axis_id, reference_id, "sim", length);
  step.trial.applied_json = R"({"tuning_iteration":)" + std::to_string(expected) + "}";
  const auto seed = 60 + 2 * static_cast<std::uint64_t>(expected);  // each task's trial its own samples
  step.trial.signals = {{"e", random_signal(length, 1, seed)}, {"u_ff", random_signal(length, 2, seed + 1)}};
  step.task_theta_json = tuning_theta(expected);
  step.metrics_json = R"({"rms":)" + std::to_string(expected + 1) + R"(e-6,"max":3e-6,"condition_number":12.5})";
  step.next_theta_json = tuning_theta(expected + 1);
  step.status = "running";
  step.status_reason = "task " + std::to_string(expected) + " learned";
  return step;
}

/// A fresh database file per test, opened with a fixed clock.
class SqliteFixture : public ::testing::Test {
 protected:
  std::filesystem::path db_path() const { return dir_.path() / "fftune.db"; }

  std::unique_ptr<sqlite::SqliteRepository> open(sqlite::SqliteOptions options = {}) {
    if (!options.clock) options.clock = clock_.clock();
    return std::make_unique<sqlite::SqliteRepository>(db_path().string(), std::move(options));
  }
  /// Closes the repository and opens the file again.
  void reopen() {
    repo_.reset();
    repo_ = open();
  }
  void SetUp() override { repo_ = open(); }
  void TearDown() override { repo_.reset(); }

  TempDir dir_;
  FixedClock clock_;
  std::unique_ptr<sqlite::SqliteRepository> repo_;
};

/// Expects `statement` to throw StorageError of `kind` whose message contains `fragment`.
#define EXPECT_STORAGE_ERROR(statement, expected_kind, fragment)                                   \
  do {                                                                                             \
    try {                                                                                          \
      statement;                                                                                   \
      ADD_FAILURE() << "no StorageError from " #statement;                                         \
    } catch (const ::fftune::storage::StorageError& error) {                                       \
      EXPECT_EQ(error.kind(), (expected_kind)) << error.what();                                    \
      EXPECT_NE(std::string(error.what()).find(fragment), std::string::npos) << error.what();      \
    }                                                                                              \
  } while (false)

}  // namespace fftune::storage::testing
