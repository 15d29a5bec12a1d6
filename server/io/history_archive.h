#pragma once
/// @file
/// The file format of `fftuned export` / `fftuned import` (docs/export-format.md): an axis's whole
/// history (storage::AxisHistory) as a gzip-compressed tar archive (POSIX pax) holding
/// `manifest.json` — format name and version, the exporting fftune and schema, every record as
/// JSON — followed by one file per signal, `signals/NNNNNN.f64`: the samples as little-endian
/// IEEE 754 float64, column-major (channel 0's samples, then channel 1's, …), the blob format of
/// storage (docs/storage.md "Blob format"), with shape, sample time and SHA-256 in the manifest.
/// libarchive writes and reads the tar and gzip layers; nothing of them is hand-written.
///
/// Reading is defensive: the archive is untrusted input. Every failure is a HistoryArchiveError
/// whose message names what is wrong (the entry, the JSON path of the manifest field, the signal
/// and its record), and nothing is returned half-read.

#include <stdexcept>
#include <string>
#include <vector>

#include "storage/history.h"
#include "storage/repository.h"

namespace fftune::server {

/// The format's name, manifest.json's "format".
inline constexpr const char* kHistoryFormatName = "fftune-axis-history";
/// The version this build writes. A reader accepts every minor version of its major version
/// (a minor version only adds fields, which older readers ignore) and refuses a higher major one.
inline constexpr int kHistoryFormatMajor = 1;
inline constexpr int kHistoryFormatMinor = 0;

/// Where a history came from (manifest.json's header fields).
struct HistoryArchiveHeader {
  std::string format_version;  ///< "MAJOR.MINOR" (written: kHistoryFormatMajor.kHistoryFormatMinor)
  std::string fftune_version;  ///< FFTUNE_VERSION_STRING of the exporter
  int schema_version = 0;      ///< the source database's schema version
  std::string source_backend;  ///< "sqlite" | "postgresql"
  std::string exported_at;     ///< ISO 8601 UTC with milliseconds
};

/// A history read back from an archive.
struct HistoryArchive {
  HistoryArchiveHeader header;
  storage::AxisHistory history;
};

/// A file that is not a readable history archive (corrupt, truncated, of an unknown version,
/// inconsistent) or that cannot be written.
class HistoryArchiveError : public std::runtime_error {
 public:
  explicit HistoryArchiveError(const std::string& message) : std::runtime_error(message) {}
};

/// What write_history_archive wrote.
struct HistoryArchiveStats {
  std::int64_t signals = 0;       ///< signal files
  std::int64_t signal_bytes = 0;  ///< their size before compression
};

/// Writes history as an archive to path ("-": standard output). A file path is written to
/// "PATH.partial" first and renamed when complete, so a failed export leaves no half file.
/// header.format_version is ignored (the version this build writes is stored).
/// @throws HistoryArchiveError naming the path and libarchive's message.
HistoryArchiveStats write_history_archive(const std::string& path, const storage::AxisHistory& history,
                                          const HistoryArchiveHeader& header);

/// Reads an archive from path ("-": standard input): manifest.json must be the first entry; every
/// signal it names must follow exactly once, with the size its shape gives and its SHA-256; no
/// other entry may appear. A higher major format version is refused before any record is read.
/// @throws HistoryArchiveError naming what is wrong.
HistoryArchive read_history_archive(const std::string& path);

/// Adds to history.references the references that its opaque JSON documents name (job params and
/// results, controller definitions and provenance, session settings, trials' "applied"): every
/// member "reference_id" holding an integer and every member whose name ends in "reference_ids"
/// holding integers, at any depth. References are never changed or deleted once stored, so
/// reading them after export_axis's snapshot is consistent. References already in the history are
/// not read again; the list stays ascending by id.
/// @return the ids named but not found in repo (listed, not fatal).
std::vector<storage::Id> add_references_named_in_documents(storage::Repository& repo, storage::AxisHistory& history);

}  // namespace fftune::server
