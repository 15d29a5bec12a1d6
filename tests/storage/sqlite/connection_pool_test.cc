// ConnectionPool: exclusive borrowing, reuse, the upper bound and its timeout.
#include "storage/sqlite/connection_pool.h"

#include <thread>

#include "tests/storage/storage_test_support.h"

namespace fftune::storage::testing {
namespace {

using sqlite::Connection;
using sqlite::ConnectionPool;

class SqliteConnectionPool : public ::testing::Test {
 protected:
  ConnectionPool::Factory factory() {
    return [this] {
      ++opened_;
      return std::make_unique<Connection>((dir_.path() / "p.db").string(), std::chrono::milliseconds(100));
    };
  }
  TempDir dir_;
  std::atomic<int> opened_{0};
};

TEST_F(SqliteConnectionPool, ReturnedConnectionIsReused) {
  ConnectionPool pool(factory(), 4, std::chrono::milliseconds(100), nullptr);
  Connection* first = nullptr;
  {
    auto lease = pool.borrow();
    first = &*lease;
  }
  auto again = pool.borrow();
  EXPECT_EQ(&*again, first);
  EXPECT_EQ(opened_, 1);
}

TEST_F(SqliteConnectionPool, ConcurrentBorrowersGetDistinctConnections) {
  ConnectionPool pool(factory(), 4, std::chrono::milliseconds(100), nullptr);
  auto a = pool.borrow();
  auto b = pool.borrow();
  EXPECT_NE(&*a, &*b);
  EXPECT_EQ(opened_, 2);
}

TEST_F(SqliteConnectionPool, BorrowBeyondTheLimitTimesOutAsUnavailable) {
  ConnectionPool pool(factory(), 1, std::chrono::milliseconds(50), nullptr);
  auto held = pool.borrow();
  EXPECT_STORAGE_ERROR(pool.borrow(), StorageError::Kind::kUnavailable, "all 1 connections");
}

TEST_F(SqliteConnectionPool, BorrowBeyondTheLimitWaitsForAReturn) {
  ConnectionPool pool(factory(), 1, std::chrono::milliseconds(5000), nullptr);
  std::optional<ConnectionPool::Lease> held(pool.borrow());
  std::thread releaser([&held] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    held.reset();
  });
  auto lease = pool.borrow();
  releaser.join();
  EXPECT_EQ(opened_, 1);
}

TEST_F(SqliteConnectionPool, ZeroConnectionsIsRejected) {
  EXPECT_THROW(ConnectionPool(factory(), 0, std::chrono::milliseconds(1), nullptr), std::invalid_argument);
}

}  // namespace
}  // namespace fftune::storage::testing
