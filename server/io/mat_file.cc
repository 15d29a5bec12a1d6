#include "server/io/mat_file.h"

#include <spdlog/spdlog.h>

#include <limits>

#include "server/io/mat_file_internal.h"

namespace fftune::server::io {
namespace internal {

std::mutex& matio_mutex() {
  static std::mutex m;
  return m;
}

ChildState& child_state() {
  static ChildState state;
  return state;
}

namespace {

// matio reports problems through a log function; its default one prints to stderr (and aborts on
// Mat_Error, which the library itself never calls). Its messages can name the temporary file, so
// they go to the daemon log only, never into an error a client sees.
void matio_log(int level, char* message) {
  if (child_state().in_child) return;
  if (level & (MATIO_LOG_LEVEL_ERROR | MATIO_LOG_LEVEL_CRITICAL | MATIO_LOG_LEVEL_WARNING)) {
    spdlog::debug("matio: {}", message ? message : "");
  }
}

}  // namespace

void prepare_matio_locked() {
  static bool initialized = false;
  if (!initialized) {
    Mat_LogInitFunc("fftuned", &matio_log);
    initialized = true;
  }
#ifdef FFTUNE_HAVE_HDF5_HEADER
  // HDF5 prints its error stack to stderr when a corrupt v7.3 file fails to open; the error is
  // reported to the client instead. The setting is per thread in a thread-safe HDF5.
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  // A file's filter ids must not make HDF5 load plugins.
  static const bool plugins_off = H5PLset_loading_state(0) >= 0;
  (void)plugins_off;
#endif
}

}  // namespace internal

using internal::check_header;
using internal::kHeaderBytes;
using internal::load_u32;
using internal::matio_mutex;
using internal::prepare_matio_locked;
using internal::TempFile;
using internal::VarPtr;

const char* mat_class_name(MatClass c) {
  switch (c) {
    case MatClass::kDouble: return "double";
    case MatClass::kSingle: return "single";
    case MatClass::kInt8: return "int8";
    case MatClass::kUint8: return "uint8";
    case MatClass::kInt16: return "int16";
    case MatClass::kUint16: return "uint16";
    case MatClass::kInt32: return "int32";
    case MatClass::kUint32: return "uint32";
    case MatClass::kInt64: return "int64";
    case MatClass::kUint64: return "uint64";
    case MatClass::kLogical: return "logical";
    case MatClass::kChar: return "char";
    case MatClass::kCell: return "cell";
    case MatClass::kStruct: return "struct";
    case MatClass::kObject: return "object";
    case MatClass::kSparse: return "sparse";
    case MatClass::kFunction: return "function_handle";
    case MatClass::kOpaque: return "opaque (MATLAB object)";
    case MatClass::kEmpty: return "empty";
    case MatClass::kUnknown: break;
  }
  return "unknown class";
}

bool MatVariableInfo::real_numeric() const {
  switch (klass) {
    case MatClass::kDouble:
    case MatClass::kSingle:
    case MatClass::kInt8:
    case MatClass::kUint8:
    case MatClass::kInt16:
    case MatClass::kUint16:
    case MatClass::kInt32:
    case MatClass::kUint32:
    case MatClass::kInt64:
    case MatClass::kUint64: return !complex;
    default: return false;
  }
}

std::size_t MatVariableInfo::numel() const {
  std::size_t n = 1;
  for (std::size_t d : dims) {
    if (d != 0 && n > std::numeric_limits<std::size_t>::max() / d) return std::numeric_limits<std::size_t>::max();
    n *= d;
  }
  return n;
}

std::string MatVariableInfo::describe() const {
  std::string s;
  for (std::size_t i = 0; i < dims.size(); ++i) s += (i ? "×" : "") + std::to_string(dims[i]);
  if (!s.empty()) s += " ";
  if (complex) s += "complex ";
  return s + mat_class_name(klass);
}

// ---------------------------------------------------------------------------------------------

const MatCapabilities& mat_capabilities() {
  static const MatCapabilities caps = [] {
    MatCapabilities c;
#ifdef FFTUNE_HAVE_HDF5_HEADER
    c.v73_read = true;
#endif
    int major = 0, minor = 0, release = 0;
    Mat_GetLibraryVersion(&major, &minor, &release);
    c.version = std::to_string(major) + "." + std::to_string(minor) + "." + std::to_string(release);
    try {
      Eigen::MatrixXd probe = Eigen::MatrixXd::Zero(64, 1);
      {
        MatWriter w(MatVersion::kV5, true);
        w.add_matrix("probe", probe);
        const std::string b = w.bytes();
        // A compressed variable is an miCOMPRESSED (15) element right after the header.
        bool swap = false;
        if (b.size() >= kHeaderBytes + 8 && check_header(b, swap) == MatVersion::kV5) {
          c.zlib = load_u32(reinterpret_cast<const unsigned char*>(b.data()) + kHeaderBytes, swap) == 15;
        }
      }
      std::lock_guard lock(matio_mutex());
      prepare_matio_locked();
      TempFile f;
      f.close_fd();
      if (mat_t* m = Mat_CreateVer(f.path().c_str(), nullptr, MAT_FT_MAT73)) {
        c.v73_write = Mat_GetVersion(m) == MAT_FT_MAT73;
        Mat_Close(m);
      }
    } catch (const std::exception& e) {
      spdlog::warn("probing matio's capabilities failed: {}", e.what());
    }
    return c;
  }();
  return caps;
}

bool is_mat_variable_name(std::string_view name) {
  if (name.empty() || name.size() > 63) return false;
  const auto alpha = [](char ch) { return (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z'); };
  if (!alpha(name[0])) return false;
  for (char ch : name) {
    if (!alpha(ch) && !(ch >= '0' && ch <= '9') && ch != '_') return false;
  }
  return true;
}

std::string mat_variable_name(std::string_view name) {
  std::string out;
  for (char ch : name) {
    const bool ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') || ch == '_';
    out += ok ? ch : '_';
  }
  if (out.empty() || !((out[0] >= 'a' && out[0] <= 'z') || (out[0] >= 'A' && out[0] <= 'Z'))) out = "x" + out;
  if (out.size() > 63) out.resize(63);
  return out;
}

// ---------------------------------------------------------------------------------------------

struct MatWriter::Handle {
  TempFile file;
  mat_t* mat = nullptr;
  matio_compression compression = MAT_COMPRESSION_NONE;
  ~Handle() {
    if (mat) {
      std::lock_guard lock(matio_mutex());
      Mat_Close(mat);
    }
  }
};

MatWriter::MatWriter(MatVersion version, bool compress) : handle_(std::make_unique<Handle>()) {
  handle_->file.close_fd();
  std::lock_guard lock(matio_mutex());
  prepare_matio_locked();
  handle_->mat = Mat_CreateVer(handle_->file.path().c_str(), nullptr, version == MatVersion::kV73 ? MAT_FT_MAT73 : MAT_FT_MAT5);
  if (!handle_->mat) {
    if (version == MatVersion::kV73) {
      throw MatError(MatErrorKind::kUnsupported, "writing v7.3 .mat files needs matio built with HDF5");
    }
    throw MatError(MatErrorKind::kSystem, "cannot create the .mat file");
  }
  handle_->compression = compress && version == MatVersion::kV5 ? MAT_COMPRESSION_ZLIB : MAT_COMPRESSION_NONE;
}

MatWriter::~MatWriter() = default;

namespace {

void check_new_name(const std::string& name, std::vector<std::string>& names) {
  if (!is_mat_variable_name(name)) throw std::invalid_argument("not a MATLAB variable name: '" + name + "'");
  for (const auto& n : names) {
    if (n == name) throw std::invalid_argument("variable '" + name + "' added twice");
  }
  names.push_back(name);
}

}  // namespace

void MatWriter::add_matrix(const std::string& name, const Eigen::Ref<const Eigen::MatrixXd>& values) {
  if (!handle_->mat) throw std::logic_error("MatWriter used after bytes()");
  check_new_name(name, names_);
  const Eigen::MatrixXd column_major = values;  // contiguous, column-major, as MATLAB stores it
  std::size_t dims[2] = {static_cast<std::size_t>(values.rows()), static_cast<std::size_t>(values.cols())};
  std::lock_guard lock(matio_mutex());
  prepare_matio_locked();
  VarPtr v(Mat_VarCreate(name.c_str(), MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, const_cast<double*>(column_major.data()),
                         MAT_F_DONT_COPY_DATA));
  if (!v || Mat_VarWrite(handle_->mat, v.get(), handle_->compression) != 0) {
    throw MatError(MatErrorKind::kSystem, "cannot write variable \"" + name + "\" to the .mat file", name);
  }
}

void MatWriter::add_scalar(const std::string& name, double value) {
  add_matrix(name, Eigen::MatrixXd::Constant(1, 1, value));
}

void MatWriter::add_text(const std::string& name, std::string_view text) {
  if (!handle_->mat) throw std::logic_error("MatWriter used after bytes()");
  check_new_name(name, names_);
  std::string copy(text);
  std::size_t dims[2] = {1, copy.size()};
  // ASCII as 8-bit chars; anything else as UTF-8 (miUTF8), which MATLAB decodes into char.
  bool ascii = true;
  for (unsigned char ch : copy) ascii = ascii && ch < 0x80;
  std::lock_guard lock(matio_mutex());
  prepare_matio_locked();
  VarPtr v(Mat_VarCreate(name.c_str(), MAT_C_CHAR, ascii ? MAT_T_UINT8 : MAT_T_UTF8, 2, dims, copy.data(), MAT_F_DONT_COPY_DATA));
  if (!v || Mat_VarWrite(handle_->mat, v.get(), handle_->compression) != 0) {
    throw MatError(MatErrorKind::kSystem, "cannot write variable \"" + name + "\" to the .mat file", name);
  }
}

std::string MatWriter::bytes() {
  if (!handle_->mat) throw std::logic_error("MatWriter::bytes() called twice");
  {
    std::lock_guard lock(matio_mutex());
    const int rc = Mat_Close(handle_->mat);
    handle_->mat = nullptr;
    if (rc != 0) throw MatError(MatErrorKind::kSystem, "cannot finish the .mat file");
  }
  std::string out = handle_->file.read_all();
  handle_->file.unlink();
  return out;
}

}  // namespace fftune::server::io
