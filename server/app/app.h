#pragma once
/// @file
/// What every handler shares: the repository, the input limits, and a cache of built axis
/// models (building a preset or parsing models costs milliseconds; loop analysis more).

#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "core/ff/controller.h"
#include "core/presets/presets.h"
#include "server/auth/access.h"
#include "server/json/json_util.h"
#include "storage/repository.h"

namespace fftune::server {

/// An axis as the handlers use it: the stored record, its core model, and its loop summary.
struct AxisView {
  storage::AxisRecord record;
  std::shared_ptr<const AxisModel> model;
  Json loop;  ///< {"stable", "spectral_radius", "peak_sensitivity_db", "channels": [{crossover_hz, …}]}
};

/// The view of an axis record with its built model: the loop summary computed (the one place
/// that pairs a model with its analysis).
AxisView view_of(storage::AxisRecord record, std::shared_ptr<const AxisModel> model);

/// Thread-safe cache of AxisModel + loop summary keyed by axis id and updated_at.
class AxisCache {
 public:
  /// @throws ApiError 404 if the axis does not exist.
  AxisView get(storage::Repository& repo, std::int64_t id, const InputLimits& limits);
  /// Keeps a view just built from a stored record (after a create or update), so that the next
  /// get() does not build the model again.
  void put(const AxisView& view);
  void forget(std::int64_t id);

 private:
  struct Entry {
    std::string updated_at;
    std::shared_ptr<const AxisModel> model;
    Json loop;
  };
  std::mutex mutex_;
  std::map<std::int64_t, Entry> entries_;  // guarded by mutex_
};

class JobRunner;

struct App {
  storage::Repository& repo;
  InputLimits limits;
  std::string version;
  AxisCache axes;
  JobRunner* jobs = nullptr;  ///< set by main() before serving
  /// Authentication (main() sets it when --auth is not off; null: off, every caller is "local").
  const AccessGuard* access = nullptr;
  /// Threads one job may use for a data-parallel kernel (the ΔF search): the cores shared out
  /// between the job workers (main(): cores / workers, at least 1).
  int compute_threads = 1;
};

/// A stored controller as its core value (with its stored signal for "ilc_signal").
/// @throws ApiError 500 if its definition does not decode.
FeedforwardController load_controller(App& app, const storage::ControllerRecord& record);

/// The loop summary of an axis (analysis on a 4000-point grid).
Json loop_summary(const AxisModel& model);

}  // namespace fftune::server
