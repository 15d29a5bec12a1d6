// The signal BLOB format: little-endian binary64, column-major, size checked on read.
#include "storage/common/signal_blob.h"

#include "tests/storage/storage_test_support.h"

namespace fftune::storage::testing {
namespace {


TEST(SignalBlob, EncodesLittleEndianColumnMajor) {
  Eigen::MatrixXd samples(2, 2);
  samples << 1.0, -2.0,  // row 0: channel 0, channel 1
      0.5, -0.0;         // row 1
  const std::vector<unsigned char> bytes = encode_signal_blob(samples);
  // binary64: 1.0 = 0x3FF0000000000000, 0.5 = 0x3FE0…, -2.0 = 0xC000…, -0.0 = 0x8000…; low byte first.
  const std::vector<unsigned char> expected = {
      0, 0, 0, 0, 0, 0, 0xF0, 0x3F,  // (0, 0) =  1.0
      0, 0, 0, 0, 0, 0, 0xE0, 0x3F,  // (1, 0) =  0.5
      0, 0, 0, 0, 0, 0, 0x00, 0xC0,  // (0, 1) = -2.0
      0, 0, 0, 0, 0, 0, 0x00, 0x80,  // (1, 1) = -0.0
  };
  EXPECT_EQ(bytes, expected);
}

TEST(SignalBlob, DecodeInvertsEncodeBitForBit) {
  const Signal signal = random_signal(123, 3, 99);
  const std::vector<unsigned char> bytes = encode_signal_blob(signal.samples());
  ASSERT_EQ(bytes.size(), 123u * 3u * 8u);
  const Eigen::MatrixXd decoded = decode_signal_blob(bytes, 123, 3);
  EXPECT_TRUE(bit_exact(signal, Signal(decoded, signal.sample_time_s())));
}

TEST(SignalBlob, EmptySignalIsAnEmptyBlob) {
  const Eigen::MatrixXd empty(0, 2);
  EXPECT_TRUE(encode_signal_blob(empty).empty());
  const Eigen::MatrixXd decoded = decode_signal_blob({}, 0, 2);
  EXPECT_EQ(decoded.rows(), 0);
  EXPECT_EQ(decoded.cols(), 2);
}

TEST(SignalBlob, WrongSizeIsCorrupt) {
  const std::vector<unsigned char> bytes(23);
  EXPECT_STORAGE_ERROR(decode_signal_blob(bytes, 3, 1), StorageError::Kind::kCorrupt, "23 bytes, expected 24");
}

TEST(SignalBlob, ImpossibleShapeIsCorrupt) {
  EXPECT_STORAGE_ERROR(decode_signal_blob({}, -1, 1), StorageError::Kind::kCorrupt, "impossible shape");
  EXPECT_STORAGE_ERROR(decode_signal_blob({}, 0, 0), StorageError::Kind::kCorrupt, "impossible shape");
  EXPECT_STORAGE_ERROR(decode_signal_blob({}, std::int64_t{1} << 40, std::int64_t{1} << 40),
                       StorageError::Kind::kCorrupt, "impossible shape");
}

}  // namespace
}  // namespace fftune::storage::testing
