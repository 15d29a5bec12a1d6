#pragma once
/// @file
/// The stored format of a signal (docs/storage.md "Blob format"), the same in every backend (an
/// SQLite BLOB, a PostgreSQL bytea).
///
/// An N × c signal is a BLOB of exactly N·c·8 bytes: IEEE 754 binary64 values, little-endian,
/// column-major (channel 0's N samples, then channel 1's, …), i.e. Eigen::MatrixXd's own memory
/// order. Length N and channel count c are stored in their own columns next to the BLOB. Values
/// are copied bit for bit (memcpy, byte-swapped on a big-endian host), so -0.0, denormals and
/// every payload bit survive.

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/signal/signal.h"

namespace fftune::storage {

/// N·c·8, the size a BLOB of N samples × c channels must have.
/// @throws StorageError(kCorrupt) if N < 0, c < 1 or the size overflows.
std::size_t signal_blob_size(std::int64_t length, std::int64_t channels);

/// Encodes samples (N × c) as described above.
std::vector<unsigned char> encode_signal_blob(const Eigen::MatrixXd& samples);

/// Decodes a BLOB of `length` samples × `channels` channels.
/// @throws StorageError(kCorrupt) if bytes.size() != signal_blob_size(length, channels), naming
///         both sizes.
Eigen::MatrixXd decode_signal_blob(std::span<const unsigned char> bytes, std::int64_t length, std::int64_t channels);

/// A stored signal read back: its blob decoded as above, with its sample time.
/// @throws StorageError(kCorrupt) "WHAT: …" if the blob does not match length × channels or the
///         values make no valid Signal (non-finite samples, sample time ≤ 0).
Signal decode_stored_signal(std::span<const unsigned char> bytes, std::int64_t length, std::int64_t channels,
                            double sample_time_s, const std::string& what);

}  // namespace fftune::storage
