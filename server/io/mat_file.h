#pragma once
/// @file
/// MATLAB .mat files in memory, through libmatio (DESIGN.md "Dependencies").
///
/// Versions: v5 (what MATLAB writes with -v6 and, zlib-compressed, with -v7, the default) is read
/// and written; v7.3 (HDF5) is read when fftuned is built against HDF5 (Debian's matio brings it;
/// mat_capabilities()). v4 files are refused: they carry no header, so any byte string might
/// parse as one.
///
/// Uploads go through read_mat_file(), which runs MatReader in a forked child process (see
/// there): HDF5 and matio are not safe on hostile input.
///
/// Who does what. matio writes every file and decodes every v5 variable that is read. The
/// directory of a file (names, classes, sizes) is read without matio, because matio's directory
/// walk (Mat_VarReadNextInfo, which Mat_VarRead also runs over every variable before the one it
/// looks for) allocates and loops by the sizes a file declares for cells and structs: a few
/// hostile bytes in a variable nobody asked for hung it (found by fuzzing). So a v5 variable is
/// handed to matio alone, copied into a file of its own after its class and size were checked,
/// and v7.3 variables are listed and read with HDF5 itself (a dataset read converts any numeric
/// type to double).
///
/// matio and HDF5 open files by path, so bytes go through a private temporary file: created with
/// mkstemp (mode 0600) in the system temporary directory ($TMPDIR, else /tmp), unlinked as soon as
/// the library has opened it (reading) or it was read back (writing). No path from a request is
/// ever opened.
///
/// What is hand-written and why (matio reads damaged files without saying so):
///  - the 128-byte header check and a walk over the top-level data elements of a v5 file (8-byte
///    tags: type, byte count): matio reads a truncated file as if it ended early, variables after
///    the cut silently absent; the walk tells "truncated in variable k" from "variable missing";
///  - the start of each v5 array (flags, dimensions, name; for a compressed one, the first few kB
///    inflated), as the MAT-file format documents it, for the directory (see above);
///  - before a compressed (v7) variable is read, its zlib stream is inflated once into a scratch
///    buffer to check that it ends and its Adler-32 checksum holds: matio inflates only the bytes
///    it needs and never looks at the checksum, so corrupted data would read as wrong numbers;
///  - a v7.3 file's top-level objects are read as MATLAB writes them (a dataset with a
///    MATLAB_class attribute, dimensions reversed; groups for structs and sparse matrices).
/// Uncompressed v6 data and HDF5 raw data carry no checksum: a flipped bit there cannot be
/// detected by anyone.
///
/// Thread safety: every matio and HDF5 call is made under one process-wide mutex (matio keeps
/// global logging state; HDF5 serializes its calls anyway). Readers and writers may be used from
/// any thread, one object from one thread at a time.

#include <Eigen/Core>
#include <cstddef>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace fftune::server::io {

/// The container a .mat file uses.
enum class MatVersion {
  kV5,   ///< MATLAB 5.0 MAT-file (save -v6, -v7; v7 compresses each variable with zlib)
  kV73,  ///< MATLAB 7.3 MAT-file: HDF5 with a 512-byte user block
};

/// What this build can do (probed once, by writing small files).
struct MatCapabilities {
  bool v73_read = false;   ///< v7.3 files are read (fftuned built against HDF5, which reads them)
  bool v73_write = false;  ///< MatWriter can write v7.3 (matio built with HDF5)
  bool zlib = false;       ///< MatWriter compresses v5 variables (matio built with zlib)
  std::string version;     ///< matio's version, e.g. "1.5.23"
};
const MatCapabilities& mat_capabilities();

/// The MATLAB class of a variable as the file declares it.
enum class MatClass { kDouble, kSingle, kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kInt64, kUint64,
                      kLogical, kChar, kCell, kStruct, kObject, kSparse, kFunction, kOpaque, kEmpty, kUnknown };

/// MATLAB's name of the class: "double", "int16", "char", "cell", "struct", "sparse", …
const char* mat_class_name(MatClass c);

/// One variable's header: what the file says it holds, before any data is read.
struct MatVariableInfo {
  std::string name;
  MatClass klass = MatClass::kUnknown;
  std::vector<std::size_t> dims;  ///< MATLAB's size(x); at least two entries
  bool complex = false;

  /// True for a real, dense numeric class (double, single, integers), logical excluded.
  bool real_numeric() const;
  /// "2×3 double", "1×12 char", "5000×1 complex double", "1×1 struct".
  std::string describe() const;
  /// Number of elements (product of dims), saturating at SIZE_MAX.
  std::size_t numel() const;
};

/// Why a file could not be read.
enum class MatErrorKind {
  kNotMat,       ///< no MAT-file header (or a v4 file)
  kUnsupported,  ///< a version this matio cannot read (v7.3 without HDF5)
  kTruncated,    ///< the file ends inside a header or a variable
  kCorrupt,      ///< framing intact but matio cannot decode it
  kWrongClass,   ///< read_real_matrix on a variable that is not real numeric
  kTooLarge,     ///< more elements than the caller allows
  kSystem,       ///< the temporary file could not be created or written
};

/// A .mat file could not be read or written. what() is safe to show a client: it never contains
/// the temporary file's path nor matio's own messages (those go to the daemon log at debug level).
class MatError : public std::runtime_error {
 public:
  MatError(MatErrorKind kind, std::string message, std::string variable = "")
      : std::runtime_error(std::move(message)), kind_(kind), variable_(std::move(variable)) {}
  MatErrorKind kind() const noexcept { return kind_; }
  /// The variable concerned, or empty for the file as a whole.
  const std::string& variable() const noexcept { return variable_; }

 private:
  MatErrorKind kind_;
  std::string variable_;
};

/// A .mat file opened from bytes. Reads the directory (every variable's header) on construction.
class MatReader {
 public:
  /// @param bytes the file; must outlive the reader (compressed variables are checked when read).
  /// @throws MatError kNotMat, kUnsupported, kTruncated, kCorrupt, kSystem.
  explicit MatReader(std::string_view bytes);
  ~MatReader();
  MatReader(const MatReader&) = delete;
  MatReader& operator=(const MatReader&) = delete;

  MatVersion version() const { return version_; }
  /// Every variable in file order (v7.3: by name), read from the file's headers only.
  const std::vector<MatVariableInfo>& variables() const { return variables_; }
  /// The variable of that name, or nullptr.
  const MatVariableInfo* find(const std::string& name) const;

  /// The data of a real numeric variable, converted to double (exact for single and integers up
  /// to 2^53), as size(x, 1) × size(x, 2). An empty variable gives a 0-row or 0-column matrix.
  /// @throws MatError kWrongClass (not real numeric, or more than 2 dimensions), kTooLarge
  ///   (numel > max_elements, checked before anything is read), kCorrupt.
  Eigen::MatrixXd read_real_matrix(const std::string& name, std::size_t max_elements) const;

 private:
  struct Handle;
  std::unique_ptr<Handle> handle_;
  MatVersion version_ = MatVersion::kV5;
  std::vector<MatVariableInfo> variables_;
};

/// What read_mat_file() found: the directory of a file and the data of the variables asked for.
class MatContents {
 public:
  MatVersion version() const { return version_; }
  const std::vector<MatVariableInfo>& variables() const { return variables_; }
  const MatVariableInfo* find(const std::string& name) const;
  /// As MatReader::read_real_matrix, for a variable read_mat_file() was asked for (the data was
  /// read then; the error it met, if any, is thrown now).
  /// @throws MatError as MatReader::read_real_matrix; kCorrupt for a variable not asked for.
  Eigen::MatrixXd read_real_matrix(const std::string& name, std::size_t max_elements) const;

 private:
  friend MatContents read_mat_file(std::string_view bytes, const std::map<std::string, std::size_t>& wanted);
  MatVersion version_ = MatVersion::kV5;
  std::vector<MatVariableInfo> variables_;
  std::map<std::string, Eigen::MatrixXd> values_;
  std::map<std::string, MatError> errors_;
};

/// Reads a .mat file with MatReader in a child process (fork), so that a library fault on a
/// damaged or hostile file cannot take the daemon with it: HDF5 1.10 reads freed memory on some
/// corrupted v7.3 files (found by fuzzing), and matio and HDF5 have long lists of such bugs. The
/// child has an address-space limit and a deadline (30 s + 1 s per 8 MiB), writes what it read
/// into a pipe and exits; its temporary files live in a private directory the parent removes.
/// `wanted`: the variables to read (when present, real numeric, 2-D) with the most elements each
/// may have; the others are only listed.
/// @throws MatError as MatReader's constructor; kCorrupt if the child crashed or ran out of time;
///   kSystem if no child could be started.
/// Thread safety: any thread; forks while holding the matio lock, so no other thread is inside
/// matio or HDF5 at that moment (the child's copies of their locks are free).
MatContents read_mat_file(std::string_view bytes, const std::map<std::string, std::size_t>& wanted);

/// Builds a .mat file in memory: add variables, then bytes().
class MatWriter {
 public:
  /// @param compress zlib-compress each variable (v5 only; ignored when matio has no zlib).
  /// @throws MatError kUnsupported (v7.3 without HDF5), kSystem.
  explicit MatWriter(MatVersion version = MatVersion::kV5, bool compress = true);
  ~MatWriter();
  MatWriter(const MatWriter&) = delete;
  MatWriter& operator=(const MatWriter&) = delete;

  /// A rows × cols double matrix. @throws std::invalid_argument for a name MATLAB would not
  /// accept (see mat_variable_name) or one given twice; MatError kSystem on a write failure.
  void add_matrix(const std::string& name, const Eigen::Ref<const Eigen::MatrixXd>& values);
  void add_scalar(const std::string& name, double value);
  /// A 1×n char row vector (UTF-8 text is stored as such; MATLAB reads it as char).
  void add_text(const std::string& name, std::string_view text);

  /// Closes the file and returns its bytes. The writer is spent afterwards.
  /// @throws MatError kSystem.
  std::string bytes();

 private:
  struct Handle;
  std::unique_ptr<Handle> handle_;
  std::vector<std::string> names_;
};

/// True if `name` is a valid MATLAB variable name: a letter, then letters, digits or '_', at
/// most 63 characters (namelengthmax).
bool is_mat_variable_name(std::string_view name);
/// `name` made into a valid MATLAB variable name: other characters become '_', a leading
/// non-letter gets an "x" in front, cut at 63 characters ("error_basis+ilc_0" → "error_basis_ilc_0").
std::string mat_variable_name(std::string_view name);

}  // namespace fftune::server::io
