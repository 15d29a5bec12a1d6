#include "storage/common/signal_blob.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

#include "storage/repository.h"

namespace fftune::storage {

static_assert(!Eigen::MatrixXd::IsRowMajor, "the blob format is column-major, as MatrixXd's storage");
static_assert(std::numeric_limits<double>::is_iec559 && sizeof(double) == 8, "float64 must be IEEE 754 binary64");
static_assert(std::endian::native == std::endian::little || std::endian::native == std::endian::big,
              "mixed-endian hosts are not supported");

namespace {

constexpr std::size_t kBytesPerSample = sizeof(double);

// The blob is little-endian; on a big-endian host each 8-byte value is reversed in place.
void to_or_from_little_endian(unsigned char* bytes, std::size_t size) {
  if constexpr (std::endian::native == std::endian::big) {
    for (std::size_t i = 0; i + kBytesPerSample <= size; i += kBytesPerSample) {
      std::reverse(bytes + i, bytes + i + kBytesPerSample);
    }
  } else {
    (void)bytes;
    (void)size;
  }
}

}  // namespace

std::size_t signal_blob_size(std::int64_t length, std::int64_t channels) {
  const auto max_values = static_cast<std::int64_t>(
      std::min<std::uint64_t>(std::numeric_limits<std::size_t>::max() / kBytesPerSample,
                              static_cast<std::uint64_t>(std::numeric_limits<Eigen::Index>::max())));
  if (length < 0 || channels < 1 || (length > 0 && channels > max_values / length)) {
    throw StorageError(StorageError::Kind::kCorrupt, "stored signal has an impossible shape: length " +
                                                         std::to_string(length) + ", channels " +
                                                         std::to_string(channels));
  }
  return static_cast<std::size_t>(length * channels) * kBytesPerSample;
}

std::vector<unsigned char> encode_signal_blob(const Eigen::MatrixXd& samples) {
  const std::size_t size = static_cast<std::size_t>(samples.size()) * kBytesPerSample;
  std::vector<unsigned char> bytes(size);
  if (size > 0) std::memcpy(bytes.data(), samples.data(), size);
  to_or_from_little_endian(bytes.data(), size);
  return bytes;
}

Eigen::MatrixXd decode_signal_blob(std::span<const unsigned char> bytes, std::int64_t length, std::int64_t channels) {
  const std::size_t expected = signal_blob_size(length, channels);
  if (bytes.size() != expected) {
    throw StorageError(StorageError::Kind::kCorrupt,
                       "stored signal blob has " + std::to_string(bytes.size()) + " bytes, expected " +
                           std::to_string(expected) + " (" + std::to_string(length) + " samples x " +
                           std::to_string(channels) + " channels x 8)");
  }
  Eigen::MatrixXd samples(static_cast<Eigen::Index>(length), static_cast<Eigen::Index>(channels));
  if (expected > 0) {
    std::memcpy(samples.data(), bytes.data(), expected);
    to_or_from_little_endian(reinterpret_cast<unsigned char*>(samples.data()), expected);
  }
  return samples;
}

Signal decode_stored_signal(std::span<const unsigned char> bytes, std::int64_t length, std::int64_t channels,
                            double sample_time_s, const std::string& what) {
  try {
    return Signal(decode_signal_blob(bytes, length, channels), sample_time_s);
  } catch (const StorageError& error) {
    throw StorageError(StorageError::Kind::kCorrupt, what + ": " + error.what());
  } catch (const std::invalid_argument& error) {  // fftune::InvalidArgument from Signal
    throw StorageError(StorageError::Kind::kCorrupt, what + ": " + error.what());
  }
}

}  // namespace fftune::storage
