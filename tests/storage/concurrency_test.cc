// Repository (every backend) under concurrent writers and readers.
#include <set>
#include <thread>

#include "tests/storage/backend_fixture.h"

namespace fftune::storage::testing {
namespace {

class Concurrency : public RepositoryTest {};

TEST_P(Concurrency, FourWritersLandEveryTrialWithDistinctIds) {
  constexpr int kThreads = 4;
  constexpr int kPerThread = 50;
  std::vector<Id> axes;
  for (int t = 0; t < kThreads; ++t) axes.push_back(repo_->create_axis(make_axis("axis" + std::to_string(t))).id);
  std::vector<std::vector<Id>> ids(kThreads);
  std::vector<std::thread> threads;
  std::atomic<int> failures{0};
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      try {
        for (int i = 0; i < kPerThread; ++i) {
          ids[t].push_back(repo_->create_trial(make_trial(axes[t], std::nullopt, i % 2 ? "lab" : "sim", 16)).id);
        }
      } catch (const std::exception& error) {
        ++failures;
        ADD_FAILURE() << error.what();
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  ASSERT_EQ(failures, 0);
  std::set<Id> distinct;
  for (const auto& list : ids) distinct.insert(list.begin(), list.end());
  EXPECT_EQ(distinct.size(), static_cast<std::size_t>(kThreads * kPerThread));
  EXPECT_EQ(repo_->list_trials({}).total, kThreads * kPerThread);
  for (int t = 0; t < kThreads; ++t) {
    TrialQuery query;
    query.axis_id = axes[t];
    EXPECT_EQ(repo_->list_trials(query).total, kPerThread);
    query.source = "lab";
    EXPECT_EQ(repo_->list_trials(query).total, kPerThread / 2);
  }
  RawAccess& raw = database();
  EXPECT_EQ(raw.count("trial_signals"), 2 * kThreads * kPerThread);
}

TEST_P(Concurrency, ReadersSeeWholeTrialsWhileWritersWrite) {
  const Id axis = repo_->create_axis(make_axis("x")).id;
  std::atomic<bool> done{false};
  std::atomic<int> failures{0};
  std::thread writer([&] {
    try {
      for (int i = 0; i < 40; ++i) repo_->create_trial(make_trial(axis, std::nullopt, "sim", 64));
    } catch (const std::exception& error) {
      ++failures;
      ADD_FAILURE() << error.what();
    }
    done = true;
  });
  std::vector<std::thread> readers;
  for (int r = 0; r < 3; ++r) {
    readers.emplace_back([&] {
      try {
        while (!done) {
          TrialQuery query;
          query.limit = 1;
          const Page<TrialRecord> page = repo_->list_trials(query);
          EXPECT_EQ(page.items.size(), page.total > 0 ? 1u : 0u);
          if (page.items.empty()) continue;
          const std::optional<TrialRecord> trial = repo_->get_trial(page.items[0].id, true);
          ASSERT_TRUE(trial);
          EXPECT_EQ(trial->signals.size(), 2u);  // never half a trial
        }
      } catch (const std::exception& error) {
        ++failures;
        ADD_FAILURE() << error.what();
      }
    });
  }
  writer.join();
  for (std::thread& reader : readers) reader.join();
  EXPECT_EQ(failures, 0);
  EXPECT_EQ(repo_->list_trials({}).total, 40);
}

FFTUNE_ON_EVERY_BACKEND(Concurrency);

}  // namespace
}  // namespace fftune::storage::testing
