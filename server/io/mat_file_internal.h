#pragma once
// Shared by mat_file.cc (writing, capabilities) and mat_reader.cc: the one lock around matio and
// HDF5, the private temporary file, byte-order helpers, the v5 header check.

#include <fcntl.h>
#include <matio.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>

#include "server/io/mat_file.h"

#if __has_include(<hdf5.h>)
#include <hdf5.h>
#define FFTUNE_HAVE_HDF5_HEADER 1
#endif

namespace fftune::server::io::internal {

/// Every matio and HDF5 call runs under this lock (see mat_file.h).
std::mutex& matio_mutex();
/// Set in a read_mat_file() child: no logging there (a logger's lock may have been held by
/// another thread of the parent when it forked), and temporary files in this directory.
struct ChildState {
  bool in_child = false;
  std::string temp_dir;
};
ChildState& child_state();
/// Installs fftuned's matio log function and silences HDF5's stderr error stack on this thread.
/// Call with matio_mutex() held, before the first matio or HDF5 call of a locked section.
void prepare_matio_locked();

/// A private temporary file: mkstemp (0600) in the system temporary directory.
class TempFile {
 public:
  TempFile() {
    std::error_code ec;
    std::filesystem::path dir = child_state().temp_dir;
    if (dir.empty()) dir = std::filesystem::temp_directory_path(ec);
    if (ec || dir.empty()) dir = "/tmp";
    std::string pattern = (dir / "fftune-mat-XXXXXX").string();
    fd_ = ::mkstemp(pattern.data());
    if (fd_ < 0) throw MatError(MatErrorKind::kSystem, "cannot create a temporary file for the .mat data");
    path_ = pattern;
  }
  ~TempFile() {
    if (fd_ >= 0) ::close(fd_);
    unlink();
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;

  const std::string& path() const { return path_; }
  void write_all(std::string_view bytes) {
    const char* p = bytes.data();
    std::size_t left = bytes.size();
    while (left > 0) {
      const ssize_t n = ::write(fd_, p, left);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) throw MatError(MatErrorKind::kSystem, "cannot write the temporary file for the .mat data");
      p += n;
      left -= static_cast<std::size_t>(n);
    }
  }
  /// The file's bytes as they are on disk now (matio wrote them through its own handle).
  std::string read_all() const {
    std::string out;
    const int fd = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw MatError(MatErrorKind::kSystem, "cannot read back the written .mat file");
    char buffer[1 << 16];
    while (true) {
      const ssize_t n = ::read(fd, buffer, sizeof buffer);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) {
        ::close(fd);
        throw MatError(MatErrorKind::kSystem, "cannot read back the written .mat file");
      }
      if (n == 0) break;
      out.append(buffer, static_cast<std::size_t>(n));
    }
    ::close(fd);
    return out;
  }
  void close_fd() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  void unlink() {
    if (!path_.empty()) ::unlink(path_.c_str());
    path_.clear();
  }

 private:
  int fd_ = -1;
  std::string path_;
};

inline std::uint32_t load_u32(const unsigned char* p, bool swap) {
  std::uint32_t v = 0;
  std::memcpy(&v, p, 4);
  return swap ? __builtin_bswap32(v) : v;
}

inline std::uint16_t load_u16(const unsigned char* p, bool swap) {
  std::uint16_t v = 0;
  std::memcpy(&v, p, 2);
  return swap ? __builtin_bswap16(v) : v;
}

inline constexpr std::size_t kHeaderBytes = 128;

/// The 128-byte header's version (v5 or v7.3); `swap`: the file's byte order is not the host's.
/// @throws MatError kNotMat, kTruncated.
MatVersion check_header(std::string_view bytes, bool& swap);

struct MatDeleter {
  void operator()(matvar_t* v) const {
    if (v) Mat_VarFree(v);
  }
};
using VarPtr = std::unique_ptr<matvar_t, MatDeleter>;

}  // namespace fftune::server::io::internal
