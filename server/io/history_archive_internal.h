#pragma once
/// @file
/// The manifest of a history archive (history_manifest.cc) as the archive layer
/// (history_archive.cc) uses it. Internal to server/io.

#include <cstdint>
#include <string>
#include <vector>

#include "server/io/history_archive.h"
#include "server/json/json_util.h"

namespace fftune::server::history_internal {

/// A signal the manifest names, to be written as (or read from) one archive entry.
struct SignalFile {
  std::string file;           ///< entry name, "signals/000001.f64"
  std::string what;           ///< the record and signal, for messages: "trials[id 17].signals.e"
  std::int64_t length = 0;
  std::int64_t channels = 1;
  double sample_time_s = 1.0;
  std::string sha256_hex;     ///< of the entry's bytes, lowercase hex
  const Signal* source = nullptr;  ///< writing: the signal to store
  Signal* target = nullptr;        ///< reading: where the decoded signal goes
};

/// SHA-256 of bytes as lowercase hex (OpenSSL). @throws HistoryArchiveError if OpenSSL fails.
std::string sha256_hex(const unsigned char* bytes, std::size_t size);

/// The manifest of history: header fields (with format_version set to this build's) and every
/// record; each signal gets the next "signals/NNNNNN.f64" name and is appended to files (with its
/// SHA-256).
Json history_to_manifest(const storage::AxisHistory& history, const HistoryArchiveHeader& header,
                         std::vector<SignalFile>& files);

/// Reads a parsed manifest into archive (signals left as placeholders) and lists in files where
/// each named signal must go (target pointers into archive.history, which must not be moved or
/// resized until the signals are read). Checks the format name and version first.
/// @throws HistoryArchiveError "manifest.json: PATH: what is wrong".
void manifest_to_history(const Json& manifest, HistoryArchive& archive, std::vector<SignalFile>& files);

}  // namespace fftune::server::history_internal
