// History archives: gzip-compressed pax tar files written and read with libarchive
// (docs/export-format.md). The manifest's JSON mapping is in history_manifest.cc.
#include "server/io/history_archive.h"

#include <archive.h>
#include <archive_entry.h>
#include <openssl/evp.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <map>
#include <memory>
#include <set>

#include "server/io/history_archive_internal.h"
#include "storage/common/signal_blob.h"

namespace fftune::server {

namespace history_internal {

std::string sha256_hex(const unsigned char* bytes, std::size_t size) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  if (EVP_Digest(bytes, size, digest, &length, EVP_sha256(), nullptr) != 1) {
    throw HistoryArchiveError("SHA-256 failed (OpenSSL)");
  }
  static constexpr char kHex[] = "0123456789abcdef";
  std::string hex;
  hex.reserve(2 * length);
  for (unsigned int i = 0; i < length; ++i) {
    hex += kHex[digest[i] >> 4];
    hex += kHex[digest[i] & 0xF];
  }
  return hex;
}

}  // namespace history_internal

namespace {

using history_internal::SignalFile;

constexpr const char* kManifestName = "manifest.json";
// The manifest holds records and signal descriptors, not samples: 256 MiB is far beyond any real
// history and keeps a hostile header from making the reader allocate without bound.
constexpr la_int64_t kMaxManifestBytes = la_int64_t{256} << 20;
constexpr std::size_t kReadChunk = std::size_t{1} << 20;

struct WriteArchiveDeleter {
  void operator()(archive* a) const noexcept { archive_write_free(a); }
};
struct ReadArchiveDeleter {
  void operator()(archive* a) const noexcept { archive_read_free(a); }
};
struct EntryDeleter {
  void operator()(archive_entry* e) const noexcept { archive_entry_free(e); }
};

std::string archive_message(archive* a) {
  const char* message = archive_error_string(a);
  return message != nullptr ? message : "unknown libarchive error";
}

std::string display_name(const std::string& path) { return path == "-" ? std::string("standard input") : path; }

class ArchiveWriter {
 public:
  ArchiveWriter(const std::string& target, const std::string& shown) : shown_(shown), archive_(archive_write_new()) {
    if (!archive_) throw HistoryArchiveError("cannot write " + shown_ + ": out of memory");
    check(archive_write_add_filter_gzip(archive_.get()), "choosing gzip");
    // Level 1: float64 samples barely compress better at higher levels, which cost several times
    // the time (docs/export-format.md "Performance").
    check(archive_write_set_filter_option(archive_.get(), "gzip", "compression-level", "1"), "setting the gzip level");
    check(archive_write_set_format_pax_restricted(archive_.get()), "choosing the tar format");
    // No zero padding after the gzip stream (gzip(1) would warn of trailing garbage, tar exit 2).
    check(archive_write_set_bytes_in_last_block(archive_.get(), 1), "setting the last block");
    check(archive_write_open_filename(archive_.get(), target == "-" ? nullptr : target.c_str()), "opening");
    mtime_ = std::time(nullptr);
  }

  void add(const std::string& name, const unsigned char* bytes, std::size_t size) {
    std::unique_ptr<archive_entry, EntryDeleter> entry(archive_entry_new());
    archive_entry_set_pathname(entry.get(), name.c_str());
    archive_entry_set_size(entry.get(), static_cast<la_int64_t>(size));
    archive_entry_set_filetype(entry.get(), AE_IFREG);
    archive_entry_set_perm(entry.get(), 0644);
    archive_entry_set_mtime(entry.get(), mtime_, 0);
    check(archive_write_header(archive_.get(), entry.get()), "writing the header of " + name);
    std::size_t written = 0;
    while (written < size) {
      const la_ssize_t n = archive_write_data(archive_.get(), bytes + written, std::min(size - written, kReadChunk));
      if (n <= 0) throw HistoryArchiveError("cannot write " + shown_ + ": " + name + ": " + archive_message(archive_.get()));
      written += static_cast<std::size_t>(n);
    }
  }

  void close() { check(archive_write_close(archive_.get()), "closing"); }

 private:
  void check(int status, const std::string& what) {
    if (status != ARCHIVE_OK && status != ARCHIVE_WARN) {
      throw HistoryArchiveError("cannot write " + shown_ + ": " + what + ": " + archive_message(archive_.get()));
    }
  }

  std::string shown_;
  std::unique_ptr<archive, WriteArchiveDeleter> archive_;
  std::time_t mtime_ = 0;
};

class ArchiveReader {
 public:
  explicit ArchiveReader(const std::string& path) : shown_(display_name(path)), archive_(archive_read_new()) {
    if (!archive_) throw HistoryArchiveError("cannot read " + shown_ + ": out of memory");
    archive_read_support_filter_gzip(archive_.get());
    archive_read_support_format_tar(archive_.get());
    if (archive_read_open_filename(archive_.get(), path == "-" ? nullptr : path.c_str(), 64 * 1024) != ARCHIVE_OK) {
      throw HistoryArchiveError("cannot read " + shown_ + ": " + archive_message(archive_.get()) +
                                " (an fftune history export is a gzip-compressed tar file)");
    }
  }

  /// The next entry's name and size, or nullopt at the end.
  std::optional<std::pair<std::string, la_int64_t>> next() {
    archive_entry* entry = nullptr;
    const int status = archive_read_next_header(archive_.get(), &entry);
    if (status == ARCHIVE_EOF) return std::nullopt;
    if (status != ARCHIVE_OK && status != ARCHIVE_WARN) {
      throw HistoryArchiveError(shown_ + " is corrupt or truncated" + where() + ": " + archive_message(archive_.get()) +
                                (last_.empty() ? " (an fftune history export is a gzip-compressed tar file)" : ""));
    }
    const char* name = archive_entry_pathname(entry);
    if (name == nullptr) throw HistoryArchiveError(shown_ + ": an entry has no name" + where());
    if (archive_entry_filetype(entry) == AE_IFDIR) return next();  // "signals/" of a file repacked by hand
    if (archive_entry_filetype(entry) != AE_IFREG) {
      throw HistoryArchiveError(shown_ + ": entry \"" + std::string(name) + "\" is not a regular file");
    }
    if (!archive_entry_size_is_set(entry)) throw HistoryArchiveError(shown_ + ": entry \"" + std::string(name) + "\" has no size");
    last_ = name;
    return std::pair{last_, archive_entry_size(entry)};
  }

  /// The current entry's data: exactly size bytes, else an error naming what.
  std::vector<unsigned char> read(la_int64_t size, const std::string& what) {
    std::vector<unsigned char> bytes;
    // Grown as data arrives, so that a header claiming a huge size costs nothing until it is met.
    bytes.reserve(static_cast<std::size_t>(std::min<la_int64_t>(size, la_int64_t{64} << 20)));
    std::vector<unsigned char> chunk(kReadChunk);
    for (;;) {
      const la_ssize_t n = archive_read_data(archive_.get(), chunk.data(), chunk.size());
      if (n < 0) {
        throw HistoryArchiveError(shown_ + " is corrupt or truncated in " + what + ": " + archive_message(archive_.get()));
      }
      if (n == 0) break;
      bytes.insert(bytes.end(), chunk.begin(), chunk.begin() + n);
      if (static_cast<la_int64_t>(bytes.size()) > size) break;
    }
    if (static_cast<la_int64_t>(bytes.size()) != size) {
      throw HistoryArchiveError(shown_ + " is truncated: " + what + " has " + std::to_string(bytes.size()) +
                                " bytes, its header says " + std::to_string(size));
    }
    return bytes;
  }

  const std::string& shown() const { return shown_; }

 private:
  std::string where() const { return last_.empty() ? std::string() : " after entry \"" + last_ + "\""; }

  std::string shown_;
  std::unique_ptr<archive, ReadArchiveDeleter> archive_;
  std::string last_;
};

// Adds the ids that a JSON document names as references to ids (see
// add_references_named_in_documents). Text that is not JSON names none.
void collect_reference_ids(const Json& value, std::set<storage::Id>& ids) {
  if (value.is_object()) {
    for (const auto& [key, member] : value.items()) {
      const bool one = key == "reference_id";
      const bool many = key.size() >= 13 && key.compare(key.size() - 13, 13, "reference_ids") == 0;
      if (one && member.is_number_integer() && member.get<std::int64_t>() > 0) ids.insert(member.get<std::int64_t>());
      if (many && member.is_array()) {
        for (const Json& item : member) {
          if (item.is_number_integer() && item.get<std::int64_t>() > 0) ids.insert(item.get<std::int64_t>());
        }
      }
      collect_reference_ids(member, ids);
    }
  } else if (value.is_array()) {
    for (const Json& item : value) collect_reference_ids(item, ids);
  }
}

void collect_reference_ids(const std::string& text, std::set<storage::Id>& ids) {
  const Json document = Json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!document.is_discarded()) collect_reference_ids(document, ids);
}

}  // namespace

HistoryArchiveStats write_history_archive(const std::string& path, const storage::AxisHistory& history,
                                          const HistoryArchiveHeader& header) {
  std::vector<SignalFile> files;
  const std::string manifest = history_internal::history_to_manifest(history, header, files).dump(1);
  const std::string target = path == "-" ? path : path + ".partial";
  const std::string shown = path == "-" ? std::string("standard output") : path;
  HistoryArchiveStats stats;
  try {
    ArchiveWriter writer(target, shown);
    writer.add(kManifestName, reinterpret_cast<const unsigned char*>(manifest.data()), manifest.size());
    for (const SignalFile& file : files) {
      const std::vector<unsigned char> bytes = storage::encode_signal_blob(file.source->samples());
      writer.add(file.file, bytes.data(), bytes.size());
      ++stats.signals;
      stats.signal_bytes += static_cast<std::int64_t>(bytes.size());
    }
    writer.close();
  } catch (...) {
    if (target != "-") std::remove(target.c_str());
    throw;
  }
  if (target != "-" && std::rename(target.c_str(), path.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    std::remove(target.c_str());
    throw HistoryArchiveError("cannot write " + path + ": rename from " + target + ": " + reason);
  }
  return stats;
}

HistoryArchive read_history_archive(const std::string& path) {
  ArchiveReader reader(path);
  const auto first = reader.next();
  if (!first) throw HistoryArchiveError(reader.shown() + " is an empty archive: it has no " + kManifestName);
  if (first->first != kManifestName) {
    throw HistoryArchiveError(reader.shown() + ": the first entry is \"" + first->first + "\", not " + kManifestName +
                              " (not an fftune history export?)");
  }
  if (first->second > kMaxManifestBytes) {
    throw HistoryArchiveError(reader.shown() + ": " + kManifestName + " has " + std::to_string(first->second) +
                              " bytes, more than the " + std::to_string(kMaxManifestBytes) + " a manifest may have");
  }
  const std::vector<unsigned char> text = reader.read(first->second, kManifestName);
  Json manifest;
  try {
    manifest = Json::parse(text.begin(), text.end());
  } catch (const Json::exception& error) {
    throw HistoryArchiveError(reader.shown() + ": " + kManifestName + " is not valid JSON: " + error.what());
  }

  HistoryArchive archive;
  std::vector<SignalFile> files;
  history_internal::manifest_to_history(manifest, archive, files);
  std::map<std::string, SignalFile*> pending;
  for (SignalFile& file : files) pending.emplace(file.file, &file);
  std::set<std::string> seen;
  while (const auto entry = reader.next()) {
    const auto& [name, size] = *entry;
    if (!seen.insert(name).second) throw HistoryArchiveError(reader.shown() + ": entry \"" + name + "\" appears twice");
    const auto it = pending.find(name);
    if (it == pending.end()) {
      throw HistoryArchiveError(reader.shown() + ": entry \"" + name + "\" is not named in " + kManifestName);
    }
    SignalFile& file = *it->second;
    const std::string what = "signal file " + name + " (" + file.what + ")";
    const std::size_t expected = storage::signal_blob_size(file.length, file.channels);
    if (size != static_cast<la_int64_t>(expected)) {
      throw HistoryArchiveError(reader.shown() + ": " + what + " has " + std::to_string(size) +
                                " bytes; the manifest says " + std::to_string(file.length) + " samples x " +
                                std::to_string(file.channels) + " channels x 8 = " + std::to_string(expected));
    }
    const std::vector<unsigned char> bytes = reader.read(size, what);
    if (history_internal::sha256_hex(bytes.data(), bytes.size()) != file.sha256_hex) {
      throw HistoryArchiveError(reader.shown() + ": " + what + " does not match its SHA-256 in the manifest (damaged)");
    }
    try {
      *file.target = Signal(storage::decode_signal_blob(bytes, file.length, file.channels), file.sample_time_s);
    } catch (const std::exception& error) {  // non-finite samples (InvalidArgument from Signal)
      throw HistoryArchiveError(reader.shown() + ": " + what + ": " + error.what());
    }
    pending.erase(it);
  }
  if (!pending.empty()) {
    const SignalFile& missing = *pending.begin()->second;
    throw HistoryArchiveError(reader.shown() + ": the manifest names signal file " + missing.file + " (" +
                              missing.what + ") but the archive has no such entry" +
                              (pending.size() > 1 ? " (and " + std::to_string(pending.size() - 1) + " more are missing)"
                                                  : std::string()));
  }
  return archive;
}

std::vector<storage::Id> add_references_named_in_documents(storage::Repository& repo, storage::AxisHistory& history) {
  std::set<storage::Id> named;
  for (const storage::TrialRecord& trial : history.trials) collect_reference_ids(trial.applied_json, named);
  for (const storage::IlcSessionHistory& session : history.ilc_sessions) {
    collect_reference_ids(session.session.settings_json, named);
  }
  for (const storage::JobHistory& job : history.jobs) {
    collect_reference_ids(job.job.params_json, named);
    collect_reference_ids(job.job.result_json, named);
  }
  for (const storage::ControllerHistory& controller : history.controllers) {
    collect_reference_ids(controller.controller.definition_json, named);
    collect_reference_ids(controller.controller.provenance_json, named);
  }
  for (const storage::TuningSessionHistory& session : history.tuning_sessions) {
    collect_reference_ids(session.session.settings_json, named);
  }
  for (const storage::ReferenceRecord& reference : history.references) named.erase(reference.id);
  std::vector<storage::Id> missing;
  for (const storage::Id id : named) {
    if (std::optional<storage::ReferenceRecord> reference = repo.get_reference(id, true)) {
      history.references.push_back(std::move(*reference));
    } else {
      missing.push_back(id);
    }
  }
  std::sort(history.references.begin(), history.references.end(),
            [](const storage::ReferenceRecord& a, const storage::ReferenceRecord& b) { return a.id < b.id; });
  return missing;
}

}  // namespace fftune::server
