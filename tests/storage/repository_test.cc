// open_repository: storage URLs.
#include "storage/repository.h"

#include "tests/storage/storage_test_support.h"

namespace fftune::storage::testing {
namespace {

std::string invalid_argument_message(const std::string& url) {
  try {
    open_repository(url);
  } catch (const std::invalid_argument& error) {
    return error.what();
  }
  ADD_FAILURE() << "no std::invalid_argument for " << url;
  return {};
}

TEST(OpenRepository, SqliteUrlOpensTheSqliteBackendAndCreatesDirectories) {
  TempDir dir;
  const std::filesystem::path path = dir.path() / "var" / "fftune.db";
  const std::unique_ptr<Repository> repo = open_repository("sqlite:" + path.string());
  ASSERT_TRUE(repo);
  EXPECT_EQ(repo->backend(), "sqlite");
  EXPECT_GE(repo->schema_version(), 1);
  EXPECT_TRUE(std::filesystem::exists(path));
}

TEST(OpenRepository, UnknownSchemeIsInvalidArgumentListingTheKnownOnes) {
  const std::string message = invalid_argument_message("bogus:x");
  EXPECT_NE(message.find("bogus:x"), std::string::npos) << message;
  EXPECT_NE(message.find("sqlite:PATH"), std::string::npos) << message;
  EXPECT_NE(message.find("postgresql://"), std::string::npos) << message;
}

TEST(OpenRepository, PostgresqlUrlOfAnUnreachableServerIsUnavailable) {
  // Both schemes select the PostgreSQL backend; nothing listens on port 1.
  for (const char* url : {"postgresql://fftune@127.0.0.1:1/fftune?connect_timeout=2",
                          "postgres://fftune@127.0.0.1:1/fftune?connect_timeout=2"}) {
    EXPECT_STORAGE_ERROR(open_repository(url), StorageError::Kind::kUnavailable, "cannot connect to");
  }
}

TEST(OpenRepository, UnknownSchemeMessageHidesAPassword) {
  const std::string message = invalid_argument_message("mysql://root:hunter2@db/x");
  EXPECT_EQ(message.find("hunter2"), std::string::npos) << message;
}

TEST(OpenRepository, SqliteUrlWithoutPathIsInvalidArgument) {
  EXPECT_NE(invalid_argument_message("sqlite:").find("no path"), std::string::npos);
}

}  // namespace
}  // namespace fftune::storage::testing
