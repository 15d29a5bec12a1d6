// SqliteRepository: stored data that does not decode is StorageError(kCorrupt), never garbage.
#include "tests/storage/storage_test_support.h"

namespace fftune::storage::testing {
namespace {

class SqliteCorruption : public SqliteFixture {
 protected:
  void SetUp() override {
    SqliteFixture::SetUp();
    const Id axis = repo_->create_axis(make_axis("x")).id;
    trial_ = repo_->create_trial(make_trial(axis, std::nullopt)).id;
    reference_ = repo_->create_reference(make_reference("p2p")).id;
  }
  void damage(const std::string& sql) {
    RawDb raw(db_path());
    raw.exec(sql);
  }
  Id trial_ = 0;
  Id reference_ = 0;
};

TEST_F(SqliteCorruption, TruncatedTrialBlobIsCorrupt) {
  damage("UPDATE trial_signals SET data = substr(data, 1, 100) WHERE name = 'u_ff'");
  EXPECT_STORAGE_ERROR(repo_->get_trial(trial_, true), StorageError::Kind::kCorrupt, "\"u_ff\"");
}

TEST_F(SqliteCorruption, BlobSizeMessageNamesBothSizes) {
  damage("UPDATE trial_signals SET data = CAST(data || x'00' AS BLOB) WHERE name = 'e'");
  EXPECT_STORAGE_ERROR(repo_->get_trial(trial_, true), StorageError::Kind::kCorrupt, "257 bytes, expected 256");
}

TEST_F(SqliteCorruption, LengthColumnThatDisagreesWithTheBlobIsCorrupt) {
  damage("UPDATE trial_signals SET length = length + 1 WHERE name = 'e'");
  EXPECT_STORAGE_ERROR(repo_->get_trial(trial_, true), StorageError::Kind::kCorrupt, "expected 264");
}

TEST_F(SqliteCorruption, TextInsteadOfBlobIsCorrupt) {
  damage("UPDATE trial_signals SET data = 'not a blob' WHERE name = 'e'");
  EXPECT_STORAGE_ERROR(repo_->get_trial(trial_, true), StorageError::Kind::kCorrupt, "BLOB");
}

TEST_F(SqliteCorruption, NonFiniteSampleIsCorrupt) {
  // Overwrite the first sample of "e" with a little-endian quiet NaN.
  damage("UPDATE trial_signals SET data = CAST(x'000000000000F87F' || substr(data, 9) AS BLOB) WHERE name = 'e'");
  EXPECT_STORAGE_ERROR(repo_->get_trial(trial_, true), StorageError::Kind::kCorrupt, "[0] is not finite");
}

TEST_F(SqliteCorruption, CorruptReferenceBlobIsCorrupt) {
  damage("UPDATE reference_signals SET data = zeroblob(3) WHERE name = 'snap'");
  EXPECT_STORAGE_ERROR(repo_->get_reference(reference_, true), StorageError::Kind::kCorrupt, "reference");
}

TEST_F(SqliteCorruption, MetadataStaysReadableWithoutSignals) {
  damage("UPDATE trial_signals SET data = zeroblob(1)");
  EXPECT_TRUE(repo_->get_trial(trial_, false));
  EXPECT_EQ(repo_->list_trials({}).total, 1);
}

}  // namespace
}  // namespace fftune::storage::testing
