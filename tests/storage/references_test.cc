// Repository (every backend): references and their signals.
#include "core/common/error.h"
#include "tests/storage/backend_fixture.h"

namespace fftune::storage::testing {
namespace {

class References : public RepositoryTest {};

TEST_P(References, CreateTakesLengthAndChannelsFromTheSignals) {
  const ReferenceRecord reference = repo_->create_reference(make_reference("star", "star", 100, 2));
  EXPECT_GT(reference.id, 0);
  EXPECT_EQ(reference.length, 100);
  EXPECT_EQ(reference.channels, 2);
  EXPECT_EQ(reference.signals.size(), 5u);
  EXPECT_FALSE(reference.stamp.created_at.empty());
}

TEST_P(References, GetWithoutSignalsLeavesThemOut) {
  const Id id = repo_->create_reference(make_reference("p2p")).id;
  const std::optional<ReferenceRecord> reference = repo_->get_reference(id, false);
  ASSERT_TRUE(reference);
  EXPECT_TRUE(reference->signals.empty());
  EXPECT_EQ(reference->name, "p2p");
  EXPECT_EQ(reference->kind, "fourth_order");
  EXPECT_EQ(reference->params_json, R"({"distance":0.01})");
  EXPECT_EQ(reference->length, 64);
  EXPECT_EQ(reference->channels, 1);
}

TEST_P(References, SignalsReadBackBitExactInOrderAfterReopen) {
  const NewReference input = make_reference("star", "star", 257, 2);
  const Id id = repo_->create_reference(input).id;
  reopen();
  const std::optional<ReferenceRecord> reference = repo_->get_reference(id, true);
  ASSERT_TRUE(reference);
  ASSERT_EQ(reference->signals.size(), input.signals.size());
  for (std::size_t i = 0; i < input.signals.size(); ++i) {
    EXPECT_EQ(reference->signals[i].name, input.signals[i].name);
    EXPECT_TRUE(bit_exact(input.signals[i].signal, reference->signals[i].signal)) << input.signals[i].name;
  }
}

TEST_P(References, GetMissingIsNullopt) { EXPECT_FALSE(repo_->get_reference(9, true)); }

TEST_P(References, ReferenceWithoutSignalsHasZeroLengthAndChannels) {
  NewReference input = make_reference("empty", "samples");
  input.signals.clear();
  const Id id = repo_->create_reference(input).id;
  const std::optional<ReferenceRecord> reference = repo_->get_reference(id, true);
  ASSERT_TRUE(reference);
  EXPECT_EQ(reference->length, 0);
  EXPECT_EQ(reference->channels, 0);
  EXPECT_TRUE(reference->signals.empty());
}

TEST_P(References, ListFiltersByKindNewestFirst) {
  const Id a = repo_->create_reference(make_reference("a", "triangle")).id;
  repo_->create_reference(make_reference("b", "fourth_order"));
  const Id c = repo_->create_reference(make_reference("c", "triangle")).id;
  ReferenceQuery query;
  query.kind = "triangle";
  const Page<ReferenceRecord> page = repo_->list_references(query);
  EXPECT_EQ(page.total, 2);
  ASSERT_EQ(page.items.size(), 2u);
  EXPECT_EQ(page.items[0].id, c);
  EXPECT_EQ(page.items[1].id, a);
  EXPECT_TRUE(page.items[0].signals.empty());
  EXPECT_EQ(repo_->list_references({}).total, 3);
}

TEST_P(References, ListPaginatesWithTotal) {
  for (int i = 0; i < 4; ++i) repo_->create_reference(make_reference("r" + std::to_string(i)));
  ReferenceQuery query;
  query.limit = 3;
  query.offset = 2;
  const Page<ReferenceRecord> page = repo_->list_references(query);
  EXPECT_EQ(page.total, 4);
  ASSERT_EQ(page.items.size(), 2u);
  EXPECT_EQ(page.items[0].name, "r1");
  EXPECT_EQ(page.items[1].name, "r0");
}

TEST_P(References, SignalsOfDifferentLengthAreRejectedAndNothingIsWritten) {
  NewReference input = make_reference("bad");
  input.signals[3].signal = random_signal(63, 1, 5);
  try {
    repo_->create_reference(input);
    FAIL() << "no InvalidArgument";
  } catch (const InvalidArgument& error) {
    EXPECT_EQ(error.field(), "signals.jerk");
    EXPECT_NE(std::string(error.what()).find("63"), std::string::npos) << error.what();
  }
  RawAccess& raw = database();
  EXPECT_EQ(raw.count("references_"), 0);
  EXPECT_EQ(raw.count("reference_signals"), 0);
}

TEST_P(References, DuplicateSignalNamesAreRejected) {
  NewReference input = make_reference("dup");
  input.signals[1].name = "position";
  try {
    repo_->create_reference(input);
    FAIL() << "no InvalidArgument";
  } catch (const InvalidArgument& error) {
    EXPECT_EQ(error.field(), "signals");
    EXPECT_NE(std::string(error.what()).find("position"), std::string::npos) << error.what();
  }
  EXPECT_EQ(repo_->list_references({}).total, 0);
}

FFTUNE_ON_EVERY_BACKEND(References);

}  // namespace
}  // namespace fftune::storage::testing
