// read_mat_file (server/io/mat_file.h): MatReader run in a forked child process, its findings
// sent back through a pipe in a small binary form that the parent parses as untrusted input.
#include <poll.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <chrono>
#include <fstream>

#include "server/io/mat_file.h"
#include "server/io/mat_file_internal.h"

namespace fftune::server::io {
namespace {

using internal::child_state;
using internal::matio_mutex;

// ---- the wire form: u32/u64 little-endian as the host writes them (same machine), strings as
// length + bytes -----------------------------------------------------------------------------

class Writer {
 public:
  void u32(std::uint32_t v) { raw(&v, 4); }
  void u64(std::uint64_t v) { raw(&v, 8); }
  void str(const std::string& s) {
    u32(static_cast<std::uint32_t>(s.size()));
    raw(s.data(), s.size());
  }
  void doubles(const double* p, std::size_t n) { raw(p, n * sizeof(double)); }
  const std::string& bytes() const { return out_; }

 private:
  void raw(const void* p, std::size_t n) { out_.append(static_cast<const char*>(p), n); }
  std::string out_;
};

class Reader {
 public:
  explicit Reader(std::string_view in) : in_(in) {}
  std::uint32_t u32() {
    std::uint32_t v = 0;
    raw(&v, 4);
    return v;
  }
  std::uint64_t u64() {
    std::uint64_t v = 0;
    raw(&v, 8);
    return v;
  }
  std::string str(std::size_t max = 1 << 20) {
    const std::uint32_t n = u32();
    if (n > max || n > in_.size() - at_) throw bad();
    std::string s(in_.substr(at_, n));
    at_ += n;
    return s;
  }
  void doubles(double* p, std::size_t n) {
    if (n > (in_.size() - at_) / sizeof(double)) throw bad();
    raw(p, n * sizeof(double));
  }
  bool done() const { return at_ == in_.size(); }
  static MatError bad() { return MatError(MatErrorKind::kCorrupt, "the .mat file could not be read: its reader sent malformed results"); }

 private:
  void raw(void* p, std::size_t n) {
    if (n > in_.size() - at_) throw bad();
    std::memcpy(p, in_.data() + at_, n);
    at_ += n;
  }
  std::string_view in_;
  std::size_t at_ = 0;
};

void write_error(Writer& w, const MatError& e) {
  w.u32(static_cast<std::uint32_t>(e.kind()));
  w.str(e.what());
  w.str(e.variable());
}

MatError read_error(Reader& r) {
  const std::uint32_t kind = r.u32();
  if (kind > static_cast<std::uint32_t>(MatErrorKind::kSystem)) throw Reader::bad();
  std::string message = r.str(4096), variable = r.str(4096);
  return MatError(static_cast<MatErrorKind>(kind), std::move(message), std::move(variable));
}

/// What the child does: read, and serialize what it found (or the file's error).
std::string child_work(std::string_view bytes, const std::map<std::string, std::size_t>& wanted) {
  Writer w;
  try {
    const MatReader reader(bytes);
    Writer body;
    body.u32(reader.version() == MatVersion::kV73 ? 1 : 0);
    body.u32(static_cast<std::uint32_t>(reader.variables().size()));
    for (const auto& v : reader.variables()) {
      body.str(v.name);
      body.u32(static_cast<std::uint32_t>(v.klass));
      body.u32(v.complex ? 1 : 0);
      body.u32(static_cast<std::uint32_t>(v.dims.size()));
      for (std::size_t d : v.dims) body.u64(d);
    }
    std::vector<std::pair<std::string, Eigen::MatrixXd>> values;
    std::vector<MatError> errors;
    for (const auto& [name, max_elements] : wanted) {
      if (!reader.find(name)) continue;
      try {
        values.emplace_back(name, reader.read_real_matrix(name, max_elements));
      } catch (const MatError& e) {
        errors.push_back(e);
      }
    }
    body.u32(static_cast<std::uint32_t>(values.size()));
    for (const auto& [name, m] : values) {
      body.str(name);
      body.u64(static_cast<std::uint64_t>(m.rows()));
      body.u64(static_cast<std::uint64_t>(m.cols()));
      body.doubles(m.data(), static_cast<std::size_t>(m.size()));
    }
    body.u32(static_cast<std::uint32_t>(errors.size()));
    for (const auto& e : errors) write_error(body, e);
    w.u32(0);
    return w.bytes() + body.bytes();
  } catch (const MatError& e) {
    w.u32(1);
    write_error(w, e);
  } catch (const std::exception&) {  // std::bad_alloc at the address-space limit, above all
    w.u32(1);
    write_error(w, MatError(MatErrorKind::kCorrupt, "the .mat file could not be read: it needs more memory than its size explains"));
  }
  return w.bytes();
}

/// What the parent parsed from the child's answer.
struct Parsed {
  MatVersion version = MatVersion::kV5;
  std::vector<MatVariableInfo> variables;
  std::map<std::string, Eigen::MatrixXd> values;
  std::map<std::string, MatError> errors;
};

void write_all(int fd, const std::string& data) {
  std::size_t at = 0;
  while (at < data.size()) {
    const ssize_t n = ::write(fd, data.data() + at, data.size() - at);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;
    at += static_cast<std::size_t>(n);
  }
}

/// The virtual size of this process in bytes (the child starts as a copy of the parent).
std::uint64_t virtual_size() {
  std::ifstream statm("/proc/self/statm");
  std::uint64_t pages = 0;
  statm >> pages;
  return pages * static_cast<std::uint64_t>(::sysconf(_SC_PAGESIZE));
}

/// Removes a directory and the files in it (the child's temporary files; no subdirectories).
void remove_dir(const std::string& dir) {
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
}

}  // namespace

const MatVariableInfo* MatContents::find(const std::string& name) const {
  for (const auto& v : variables_) {
    if (v.name == name) return &v;
  }
  return nullptr;
}

Eigen::MatrixXd MatContents::read_real_matrix(const std::string& name, std::size_t max_elements) const {
  if (auto e = errors_.find(name); e != errors_.end()) throw e->second;
  const auto v = values_.find(name);
  if (v == values_.end()) throw MatError(MatErrorKind::kCorrupt, "variable \"" + name + "\" was not read", name);
  if (static_cast<std::size_t>(v->second.size()) > max_elements) {
    throw MatError(MatErrorKind::kTooLarge, "variable \"" + name + "\" has more than " + std::to_string(max_elements) + " elements", name);
  }
  return v->second;
}

namespace {

/// @throws the file's MatError the child reported, or kCorrupt for a malformed answer.
Parsed parse_results(std::string_view wire, const std::map<std::string, std::size_t>& wanted) {
  Reader r(wire);
  const std::uint32_t status = r.u32();
  if (status == 1) throw read_error(r);
  if (status != 0) throw Reader::bad();
  Parsed out;
  auto& variables = out.variables;
  auto& values = out.values;
  auto& errors = out.errors;
  const std::uint32_t version = r.u32();
  if (version > 1) throw Reader::bad();
  out.version = version == 1 ? MatVersion::kV73 : MatVersion::kV5;
  const std::uint32_t count = r.u32();
  if (count > wire.size()) throw Reader::bad();
  for (std::uint32_t i = 0; i < count; ++i) {
    MatVariableInfo v;
    v.name = r.str(4096);
    const std::uint32_t klass = r.u32();
    if (klass > static_cast<std::uint32_t>(MatClass::kUnknown)) throw Reader::bad();
    v.klass = static_cast<MatClass>(klass);
    v.complex = r.u32() != 0;
    const std::uint32_t rank = r.u32();
    if (rank > 64) throw Reader::bad();
    for (std::uint32_t d = 0; d < rank; ++d) v.dims.push_back(static_cast<std::size_t>(r.u64()));
    variables.push_back(std::move(v));
  }
  const std::uint32_t nvalues = r.u32();
  for (std::uint32_t i = 0; i < nvalues; ++i) {
    std::string name = r.str(4096);
    const std::uint64_t rows = r.u64(), cols = r.u64();
    const auto w = wanted.find(name);
    // Only what was asked for, at most as large as allowed: the child is not trusted either.
    if (w == wanted.end() || (cols != 0 && rows > w->second / cols) || values.count(name)) throw Reader::bad();
    Eigen::MatrixXd m(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
    r.doubles(m.data(), static_cast<std::size_t>(rows * cols));
    values.emplace(std::move(name), std::move(m));
  }
  const std::uint32_t nerrors = r.u32();
  if (nerrors > wanted.size()) throw Reader::bad();
  for (std::uint32_t i = 0; i < nerrors; ++i) {
    MatError e = read_error(r);
    if (!wanted.count(e.variable())) throw Reader::bad();
    errors.emplace(e.variable(), e);
  }
  if (!r.done()) throw Reader::bad();
  return out;
}

}  // namespace

MatContents read_mat_file(std::string_view bytes, const std::map<std::string, std::size_t>& wanted) {
  // A private directory for the child's temporary files, removed whatever happens to the child.
  std::error_code ec;
  std::filesystem::path base = std::filesystem::temp_directory_path(ec);
  if (ec || base.empty()) base = "/tmp";
  std::string dir = (base / "fftune-matread-XXXXXX").string();
  if (!::mkdtemp(dir.data())) throw MatError(MatErrorKind::kSystem, "cannot create a temporary directory for the .mat data");
  struct DirGuard {
    std::string path;
    ~DirGuard() { remove_dir(path); }
  } guard{dir};

  std::uint64_t wanted_bytes = 0;
  for (const auto& [_, n] : wanted) wanted_bytes += static_cast<std::uint64_t>(n) * 8;
  const std::uint64_t address_limit = virtual_size() + (std::uint64_t{2} << 30) + 3 * wanted_bytes + 2 * bytes.size();
  const auto deadline_s = 30 + static_cast<int>(bytes.size() >> 23);

  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw MatError(MatErrorKind::kSystem, "cannot create a pipe for the .mat reader");
  pid_t pid = -1;
  {
    std::unique_lock lock(matio_mutex());  // no other thread inside matio or HDF5 while forking
    internal::prepare_matio_locked();
#ifdef FFTUNE_HAVE_HDF5_HEADER
    static const bool hdf5_ready = H5open() >= 0;  // once here, not in every child (a few ms)
    (void)hdf5_ready;
#endif
    pid = ::fork();
    lock.unlock();  // in both processes: the child's copy was held by this very thread
  }
  if (pid == 0) {
    // The child: one thread, a copy of the parent. Touch nothing of the parent's (sockets,
    // database, loggers), read, report, _exit (no destructors, no atexit handlers).
    ::close(fds[0]);
    child_state().in_child = true;
    child_state().temp_dir = dir;
    for (int sig : {SIGTERM, SIGINT, SIGHUP}) ::signal(sig, SIG_DFL);  // not the daemon's handlers
    ::signal(SIGPIPE, SIG_IGN);
    const rlimit limit{address_limit, address_limit};
    ::setrlimit(RLIMIT_AS, &limit);
    ::alarm(static_cast<unsigned>(deadline_s + 5));
    write_all(fds[1], child_work(bytes, wanted));
    ::_exit(0);
  }
  ::close(fds[1]);
  if (pid < 0) {
    ::close(fds[0]);
    throw MatError(MatErrorKind::kSystem, "cannot start the .mat reader");
  }

  std::string wire;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(deadline_s);
  // The most a well-behaved child sends: the directory (bounded by the file) and the data asked for.
  const std::uint64_t max_wire = wanted_bytes + 64 * bytes.size() + (1 << 20);
  bool timed_out = false, too_much = false;
  char buffer[1 << 16];
  while (true) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()).count();
    if (left <= 0) {
      timed_out = true;
      break;
    }
    pollfd p{fds[0], POLLIN, 0};
    const int ready = ::poll(&p, 1, static_cast<int>(std::min<long long>(left, 1000)));
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) continue;
    const ssize_t n = ::read(fds[0], buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    wire.append(buffer, static_cast<std::size_t>(n));
    if (wire.size() > max_wire) {
      too_much = true;
      break;
    }
  }
  ::close(fds[0]);
  if (timed_out || too_much) ::kill(pid, SIGKILL);
  int status = 0;
  bool reaped = true;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno == EINTR) continue;
    reaped = false;  // ECHILD: SIGCHLD ignored, the child reaped itself; judge by its answer alone
    break;
  }
  if (timed_out) {
    spdlog::warn(".mat reader (pid {}) stopped after {} s", pid, deadline_s);
    throw MatError(MatErrorKind::kCorrupt, "the .mat file could not be read within " + std::to_string(deadline_s) + " s (corrupt?)");
  }
  if (too_much || (reaped && (!WIFEXITED(status) || WEXITSTATUS(status) != 0))) {
    if (WIFSIGNALED(status)) spdlog::warn(".mat reader (pid {}) died of signal {} on an upload", pid, WTERMSIG(status));
    throw MatError(MatErrorKind::kCorrupt, "the .mat file could not be read: it is corrupt (the reader failed on it)");
  }
  Parsed parsed = parse_results(wire, wanted);
  MatContents contents;
  contents.version_ = parsed.version;
  contents.variables_ = std::move(parsed.variables);
  contents.values_ = std::move(parsed.values);
  contents.errors_ = std::move(parsed.errors);
  return contents;
}

}  // namespace fftune::server::io
