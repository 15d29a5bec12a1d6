#pragma once
/// @file
/// The on-disk format of a stored signal (docs/storage.md "Blob format").
///
/// An N × c signal is a BLOB of exactly N·c·8 bytes: IEEE 754 binary64 values, little-endian,
/// column-major (channel 0's N samples, then channel 1's, …), i.e. Eigen::MatrixXd's own memory
/// order. Length N and channel count c are stored in their own columns next to the BLOB. Values
/// are copied bit for bit (memcpy, byte-swapped on a big-endian host), so -0.0, denormals and
/// every payload bit survive.

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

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

}  // namespace fftune::storage
