// ConnectionPool and PeerConnections (server/http/connection_limits.h).
#include "server/http/connection_limits.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

namespace fftune::server {
namespace {

using namespace std::chrono_literals;

/// A gate the tasks wait at until the test opens it.
struct Gate {
  std::mutex m;
  std::condition_variable cv;
  bool open = false;
  void wait() {
    std::unique_lock lock(m);
    cv.wait(lock, [this] { return open; });
  }
  void release() {
    {
      std::lock_guard lock(m);
      open = true;
    }
    cv.notify_all();
  }
};

TEST(ConnectionPool, StartsAThreadPerBlockedTaskUpToTheCapAndRefusesBeyondIt) {
  ConnectionPool pool(2, 50);
  Gate gate;
  std::atomic<int> started{0};
  for (int i = 0; i < 50; ++i) ASSERT_TRUE(pool.try_submit([&] {
    ++started;
    gate.wait();
  })) << "task " << i;
  // Every task runs at once although only 2 threads were kept ready: none waits for another.
  for (int i = 0; i < 200 && started < 50; ++i) std::this_thread::sleep_for(10ms);
  EXPECT_EQ(started, 50);
  EXPECT_EQ(pool.threads(), 50u);
  EXPECT_EQ(pool.pending(), 50u);
  bool ran = false;
  EXPECT_FALSE(pool.try_submit([&] { ran = true; }));
  gate.release();
  pool.shutdown();
  EXPECT_FALSE(ran);
  EXPECT_EQ(pool.threads(), 0u);
  EXPECT_FALSE(pool.try_submit([] {}));  // after shutdown
}

TEST(ConnectionPool, ThreadsBeyondTheReadyOnesEndWhenIdle) {
  ConnectionPool pool(1, 10, 100ms);
  Gate gate;
  for (int i = 0; i < 6; ++i) ASSERT_TRUE(pool.try_submit([&] { gate.wait(); }));
  for (int i = 0; i < 200 && pool.threads() < 6; ++i) std::this_thread::sleep_for(5ms);
  EXPECT_EQ(pool.threads(), 6u);
  gate.release();
  for (int i = 0; i < 300 && pool.threads() > 1; ++i) std::this_thread::sleep_for(10ms);
  EXPECT_EQ(pool.threads(), 1u);
  EXPECT_EQ(pool.pending(), 0u);
  std::atomic<bool> ran{false};
  ASSERT_TRUE(pool.try_submit([&] { ran = true; }));
  pool.shutdown();
  EXPECT_TRUE(ran);
}

TEST(ConnectionPool, ATaskThatThrowsLeavesThePoolWorking) {
  ConnectionPool pool(1, 4);
  ASSERT_TRUE(pool.try_submit([] { throw std::runtime_error("boom"); }));
  std::atomic<bool> ran{false};
  ASSERT_TRUE(pool.try_submit([&] { ran = true; }));
  pool.shutdown();
  EXPECT_TRUE(ran);
}

TEST(ConnectionPool, RejectsImpossibleSizes) {
  EXPECT_THROW(ConnectionPool(1, 0), std::invalid_argument);
  EXPECT_THROW(ConnectionPool(5, 4), std::invalid_argument);
}

TEST(PeerConnections, CountsPerAddressAndReleasesWithTheLease) {
  PeerConnections peers(2);
  auto a1 = peers.try_acquire("10.0.0.1");
  auto a2 = peers.try_acquire("10.0.0.1");
  ASSERT_TRUE(a1 && a2);
  EXPECT_FALSE(peers.try_acquire("10.0.0.1"));
  auto b1 = peers.try_acquire("10.0.0.2");  // another address is not affected
  EXPECT_TRUE(b1);
  EXPECT_EQ(peers.count("10.0.0.1"), 2u);
  a1.reset();
  EXPECT_EQ(peers.count("10.0.0.1"), 1u);
  EXPECT_TRUE(peers.try_acquire("10.0.0.1"));  // a temporary: released at once
  EXPECT_EQ(peers.count("10.0.0.1"), 1u);
  a2.reset();
  b1.reset();
  EXPECT_EQ(peers.count("10.0.0.1"), 0u);
  EXPECT_EQ(peers.count("10.0.0.2"), 0u);
}

TEST(PeerConnections, ZeroMeansNoLimit) {
  PeerConnections peers(0);
  std::vector<PeerConnections::Lease> held;
  for (int i = 0; i < 1000; ++i) {
    auto lease = peers.try_acquire("::1");
    ASSERT_TRUE(lease);
    held.push_back(std::move(*lease));
  }
  EXPECT_EQ(peers.count("::1"), 1000u);
}

}  // namespace
}  // namespace fftune::server
