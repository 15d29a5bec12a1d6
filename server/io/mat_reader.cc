// MatReader (server/io/mat_file.h): the header check, the v5 directory walk, the zlib check, v7.3
// through HDF5, and one validated variable at a time through matio.
#include <zlib.h>

#include <bit>
#include <cstdio>
#include <vector>

#include "server/io/mat_file.h"
#include "server/io/mat_file_internal.h"

namespace fftune::server::io {

namespace internal {

constexpr bool kLittleEndianHost = std::endian::native == std::endian::little;
constexpr const char* kV4Text = "the body looks like a MATLAB v4 .mat file, which is not read: save it with -v7 (or -v7.3)";

/// True if the bytes start like a MATLAB v4 file: a 20-byte matrix header (type MOPT, rows,
/// columns, imaginary flag, name length) then a NUL-terminated printable name.
bool looks_like_v4(std::string_view bytes) {
  const auto* u = reinterpret_cast<const unsigned char*>(bytes.data());
  for (bool swap : {false, true}) {
    if (bytes.size() < 21) return false;
    const std::uint32_t type = load_u32(u, swap), imagf = load_u32(u + 12, swap), namlen = load_u32(u + 16, swap);
    const std::uint32_t m = type / 1000, o = (type / 100) % 10, p = (type / 10) % 10, t = type % 10;
    if (m > 4 || o != 0 || p > 5 || t > 2 || imagf > 1 || namlen < 2 || namlen > 64 || bytes.size() < 20 + namlen) continue;
    bool printable = u[20 + namlen - 1] == 0;
    for (std::uint32_t i = 0; i + 1 < namlen; ++i) printable = printable && u[20 + i] >= 0x21 && u[20 + i] < 0x7f;
    if (printable) return true;
  }
  return false;
}

/// Header check; returns the version. `swap`: the file's byte order differs from the host's.
MatVersion check_header(std::string_view bytes, bool& swap) {
  const auto* u = reinterpret_cast<const unsigned char*>(bytes.data());
  const bool looks_like_mat = bytes.substr(0, 6) == "MATLAB";
  if (bytes.size() < kHeaderBytes) {
    if (looks_like_mat) {
      throw MatError(MatErrorKind::kTruncated, "the .mat file is truncated: it ends inside its 128-byte header (" +
                                                   std::to_string(bytes.size()) + " bytes)");
    }
    if (looks_like_v4(bytes)) throw MatError(MatErrorKind::kNotMat, kV4Text);
    throw MatError(MatErrorKind::kNotMat, "the body is not a MATLAB .mat file (" + std::to_string(bytes.size()) +
                                              " bytes, shorter than a MAT-file header)");
  }
  // Bytes 126–127: "IM" if the file was written little-endian ('M' 'I' as a u16), "MI" otherwise.
  const bool little_file = u[126] == 'I' && u[127] == 'M';
  const bool big_file = u[126] == 'M' && u[127] == 'I';
  if (!little_file && !big_file) {
    if (!looks_like_mat && looks_like_v4(bytes)) throw MatError(MatErrorKind::kNotMat, kV4Text);
    throw MatError(MatErrorKind::kNotMat, looks_like_mat
                                              ? "the body is not a MATLAB v5, v7 or v7.3 .mat file (v4 files and other "
                                                "MAT-file variants are not read; save with -v7)"
                                              : "the body is not a MATLAB .mat file (no MAT-file header)");
  }
  swap = little_file != kLittleEndianHost;
  const std::uint16_t version = load_u16(u + 124, swap);
  if (version == 0x0100) return MatVersion::kV5;
  if (version == 0x0200) return MatVersion::kV73;
  throw MatError(MatErrorKind::kNotMat, "unknown MAT-file version 0x" + [&] {
    char buf[8];
    std::snprintf(buf, sizeof buf, "%04x", version);
    return std::string(buf);
  }() + " in the header (v5/v7 is 0x0100, v7.3 is 0x0200)");
}

}  // namespace internal

namespace {

using internal::check_header;
using internal::kHeaderBytes;
using internal::load_u32;
using internal::matio_mutex;
using internal::prepare_matio_locked;
using internal::TempFile;
using internal::VarPtr;

/// A top-level data element of a v5 file: where its data starts, how long it is.
struct V5Element {
  std::size_t offset;
  std::uint32_t nbytes;
  bool compressed;
};

/// Walks the top-level data elements of a v5 file (8-byte tags: type, byte count) and returns
/// them. @throws MatError kTruncated if the last one runs past the end.
std::vector<V5Element> walk_v5_elements(std::string_view bytes, bool swap) {
  const auto* u = reinterpret_cast<const unsigned char*>(bytes.data());
  std::vector<V5Element> elements;
  std::size_t offset = kHeaderBytes, count = 0;
  while (offset < bytes.size()) {
    const std::size_t left = bytes.size() - offset;
    if (left < 8) {
      throw MatError(MatErrorKind::kTruncated, "the .mat file is truncated: it ends inside the tag of variable " +
                                                   std::to_string(count + 1) + " (" + std::to_string(bytes.size()) + " bytes)");
    }
    const std::uint32_t type = load_u32(u + offset, swap);
    const std::uint32_t nbytes = load_u32(u + offset + 4, swap);
    if ((type >> 16) != 0 || (type != 14 && type != 15)) {
      // Neither miMATRIX nor miCOMPRESSED at the top level: not something MATLAB writes.
      throw MatError(MatErrorKind::kCorrupt, "the .mat file is corrupt: element " + std::to_string(count + 1) + " at byte " +
                                                 std::to_string(offset) + " is not a variable (type " + std::to_string(type) + ")");
    }
    if (nbytes > left - 8) {
      throw MatError(MatErrorKind::kTruncated, "the .mat file is truncated: variable " + std::to_string(count + 1) + " needs " +
                                                   std::to_string(nbytes) + " bytes after its tag at byte " + std::to_string(offset) +
                                                   ", the file has " + std::to_string(left - 8));
    }
    elements.push_back({offset + 8, nbytes, type == 15});
    offset += 8 + static_cast<std::size_t>(nbytes);
    ++count;
  }
  return elements;
}

enum class Inflated { kWhole, kCorrupt, kTooLarge };

/// Inflates a zlib stream into a scratch buffer, keeping nothing: kWhole only if the stream ends
/// where it should with its Adler-32 checksum right. matio inflates only the bytes it needs and
/// does not look at the checksum, so a corrupted compressed variable would otherwise be read as
/// wrong numbers without a word.
Inflated check_zlib_stream(const unsigned char* data, std::uint32_t size, std::size_t max_output) {
  z_stream z{};
  if (inflateInit(&z) != Z_OK) return Inflated::kCorrupt;
  z.next_in = const_cast<unsigned char*>(data);  // zlib's API is not const-correct; it does not write
  z.avail_in = size;
  static thread_local unsigned char scratch[1 << 16];
  std::size_t produced = 0;
  int rc = Z_OK;
  while (rc == Z_OK) {
    z.next_out = scratch;
    z.avail_out = sizeof scratch;
    rc = inflate(&z, Z_NO_FLUSH);
    produced += sizeof scratch - z.avail_out;
    if (produced > max_output) {
      inflateEnd(&z);
      return Inflated::kTooLarge;
    }
  }
  inflateEnd(&z);
  return rc == Z_STREAM_END ? Inflated::kWhole : Inflated::kCorrupt;
}

MatClass class_of(const matvar_t& v) {
  if (v.isLogical) return MatClass::kLogical;
  switch (v.class_type) {
    case MAT_C_DOUBLE: return MatClass::kDouble;
    case MAT_C_SINGLE: return MatClass::kSingle;
    case MAT_C_INT8: return MatClass::kInt8;
    case MAT_C_UINT8: return MatClass::kUint8;
    case MAT_C_INT16: return MatClass::kInt16;
    case MAT_C_UINT16: return MatClass::kUint16;
    case MAT_C_INT32: return MatClass::kInt32;
    case MAT_C_UINT32: return MatClass::kUint32;
    case MAT_C_INT64: return MatClass::kInt64;
    case MAT_C_UINT64: return MatClass::kUint64;
    case MAT_C_CHAR: return MatClass::kChar;
    case MAT_C_CELL: return MatClass::kCell;
    case MAT_C_STRUCT: return MatClass::kStruct;
    case MAT_C_OBJECT: return MatClass::kObject;
    case MAT_C_SPARSE: return MatClass::kSparse;
    case MAT_C_FUNCTION: return MatClass::kFunction;
    case MAT_C_OPAQUE: return MatClass::kOpaque;
    case MAT_C_EMPTY: return MatClass::kEmpty;
  }
  return MatClass::kUnknown;
}

template <typename T>
void convert(const void* data, std::size_t rows, std::size_t cols, Eigen::MatrixXd& out) {
  const T* p = static_cast<const T*>(data);
  // MATLAB stores column-major, as Eigen does by default.
  for (std::size_t c = 0; c < cols; ++c) {
    for (std::size_t r = 0; r < rows; ++r) {
      out(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = static_cast<double>(p[c * rows + r]);
    }
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Reading. The directory (names, classes, sizes) is read here without matio: matio's own
// directory walk (Mat_VarReadNextInfo, which Mat_VarRead also runs over every variable before
// the one asked for) allocates and loops by the sizes a file declares for cells and structs, so
// a few hostile bytes in a variable nobody asked for hang or exhaust the daemon. A v5 variable
// that is read is handed to matio alone, in a file of its own; a v7.3 one is read with HDF5.

namespace {

/// The start of a v5 array (miMATRIX data): flags, dimensions, name.
struct V5ArrayHeader {
  MatClass klass = MatClass::kUnknown;
  bool complex = false;
  std::vector<std::size_t> dims;
  std::string name;
};

/// One subelement of an miMATRIX: its type and data; `next` is the offset after it (padded to 8).
struct SubElement {
  std::uint32_t type = 0;
  std::size_t data = 0, size = 0, next = 0;
};

bool read_subelement(const unsigned char* p, std::size_t n, std::size_t at, bool swap, SubElement& out) {
  if (at + 8 > n) return false;
  const std::uint32_t first = load_u32(p + at, swap);
  if ((first >> 16) != 0) {  // small data element: 2-byte count, 2-byte type, ≤ 4 bytes of data
    out = {first & 0xffff, at + 4, first >> 16, at + 8};
    return out.size <= 4;
  }
  const std::uint32_t size = load_u32(p + at + 4, swap);
  if (size > n - at - 8) return false;
  out = {first, at + 8, size, at + 8 + ((static_cast<std::size_t>(size) + 7) / 8) * 8};
  return true;
}

MatClass class_from_id(std::uint32_t id, bool logical) {
  if (logical) return MatClass::kLogical;
  switch (id) {
    case 1: return MatClass::kCell;
    case 2: return MatClass::kStruct;
    case 3: return MatClass::kObject;
    case 4: return MatClass::kChar;
    case 5: return MatClass::kSparse;
    case 6: return MatClass::kDouble;
    case 7: return MatClass::kSingle;
    case 8: return MatClass::kInt8;
    case 9: return MatClass::kUint8;
    case 10: return MatClass::kInt16;
    case 11: return MatClass::kUint16;
    case 12: return MatClass::kInt32;
    case 13: return MatClass::kUint32;
    case 14: return MatClass::kInt64;
    case 15: return MatClass::kUint64;
    case 16: return MatClass::kFunction;
    case 17: return MatClass::kOpaque;
    default: return MatClass::kUnknown;
  }
}

/// Parses flags, dimensions and name from the first bytes of an array's data (MAT-File Format,
/// "miMATRIX Format"). Opaque arrays (MATLAB objects such as string or datetime) have no
/// dimensions subelement; they count as 1×1. Any other class without one is corrupt: matio reads
/// the subelement after the flags as the dimensions whatever its type (fuzz_mat: an miINT8 there
/// read as 1 × 2³¹ made matio allocate 2 GiB for a 368-byte file that fftune had taken as 1×1).
bool parse_array_header(const unsigned char* p, std::size_t n, bool swap, V5ArrayHeader& out) {
  SubElement flags, next;
  if (!read_subelement(p, n, 0, swap, flags) || flags.type != 6 /*miUINT32*/ || flags.size != 8) return false;
  const std::uint32_t word = load_u32(p + flags.data, swap);
  const std::uint32_t bits = (word >> 8) & 0xff;
  out.klass = class_from_id(word & 0xff, (bits & 0x02) != 0);
  out.complex = (bits & 0x08) != 0;
  if (!read_subelement(p, n, flags.next, swap, next)) return false;
  if (next.type == 5 /*miINT32*/) {
    if (next.size % 4 != 0 || next.size < 8 || next.size > 4 * 32) return false;
    for (std::size_t i = 0; i < next.size / 4; ++i) {
      const auto d = static_cast<std::int32_t>(load_u32(p + next.data + 4 * i, swap));
      if (d < 0) return false;
      out.dims.push_back(static_cast<std::size_t>(d));
    }
    if (!read_subelement(p, n, next.next, swap, next)) return false;
  } else if (out.klass == MatClass::kOpaque) {
    out.dims = {1, 1};
  } else {
    return false;
  }
  if (next.type != 1 /*miINT8*/ && next.type != 16 /*miUTF8*/) return false;
  out.name.assign(reinterpret_cast<const char*>(p + next.data), next.size);
  return true;
}

/// The first bytes of a compressed element, inflated (enough for an array header; names are at
/// most a few kB).
std::string inflate_prefix(const unsigned char* data, std::uint32_t size, std::size_t want) {
  std::string out(want, '\0');
  z_stream z{};
  if (inflateInit(&z) != Z_OK) return {};
  z.next_in = const_cast<unsigned char*>(data);  // zlib's API is not const-correct; it does not write
  z.avail_in = size;
  z.next_out = reinterpret_cast<unsigned char*>(out.data());
  z.avail_out = static_cast<uInt>(want);
  int rc = Z_OK;
  while (rc == Z_OK && z.avail_out > 0) rc = inflate(&z, Z_NO_FLUSH);
  const std::size_t produced = want - z.avail_out;
  inflateEnd(&z);
  if (rc != Z_OK && rc != Z_STREAM_END && rc != Z_BUF_ERROR) return {};
  out.resize(produced);
  return out;
}

#ifdef FFTUNE_HAVE_HDF5_HEADER
/// A HDF5 id closed on scope exit.
struct H5Id {
  hid_t id = -1;
  herr_t (*close)(hid_t) = nullptr;
  H5Id(hid_t i, herr_t (*c)(hid_t)) : id(i), close(c) {}
  ~H5Id() {
    if (id >= 0 && close) close(id);
  }
  H5Id(const H5Id&) = delete;
  H5Id& operator=(const H5Id&) = delete;
  explicit operator bool() const { return id >= 0; }
};

/// A string attribute of an object ("" if absent or not a string).
std::string string_attribute(hid_t object, const char* name) {
  if (H5Aexists(object, name) <= 0) return "";
  H5Id attr(H5Aopen(object, name, H5P_DEFAULT), H5Aclose);
  if (!attr) return "";
  H5Id type(H5Aget_type(attr.id), H5Tclose);
  if (!type || H5Tget_class(type.id) != H5T_STRING || H5Tis_variable_str(type.id) > 0) return "";
  const std::size_t size = H5Tget_size(type.id);
  if (size == 0 || size > 256) return "";
  std::string out(size, '\0');
  H5Id memtype(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(memtype.id, size);
  if (H5Aread(attr.id, memtype.id, out.data()) < 0) return "";
  while (!out.empty() && out.back() == '\0') out.pop_back();
  return out;
}

MatClass class_from_name(const std::string& c) {
  static const std::pair<const char*, MatClass> names[] = {
      {"double", MatClass::kDouble}, {"single", MatClass::kSingle},   {"int8", MatClass::kInt8},     {"uint8", MatClass::kUint8},
      {"int16", MatClass::kInt16},   {"uint16", MatClass::kUint16},   {"int32", MatClass::kInt32},   {"uint32", MatClass::kUint32},
      {"int64", MatClass::kInt64},   {"uint64", MatClass::kUint64},   {"logical", MatClass::kLogical}, {"char", MatClass::kChar},
      {"cell", MatClass::kCell},     {"struct", MatClass::kStruct},   {"function_handle", MatClass::kFunction}};
  for (const auto& [n, k] : names) {
    if (c == n) return k;
  }
  return c.empty() ? MatClass::kUnknown : MatClass::kObject;
}

herr_t collect_name(hid_t, const char* name, const H5L_info_t* link, void* names) {
  // Only hard links: a soft or external link could name another object or, worse, another file
  // on this machine. Not #refs# and #subsystem# (MATLAB's own).
  if (name && name[0] != '#' && link && link->type == H5L_TYPE_HARD) static_cast<std::vector<std::string>*>(names)->push_back(name);
  return 0;
}

/// A top-level object of a v7.3 file as MATLAB writes it: a dataset with a MATLAB_class
/// attribute (dims reversed: HDF5 is row-major), a compound type for complex data, MATLAB_empty
/// for empty arrays; a group for a struct or (with MATLAB_sparse) a sparse matrix.
MatVariableInfo v73_info(hid_t file, const std::string& name) {
  MatVariableInfo info;
  info.name = name;
  H5Id object(H5Oopen(file, name.c_str(), H5P_DEFAULT), H5Oclose);
  if (!object) throw MatError(MatErrorKind::kCorrupt, "the v7.3 .mat file is corrupt: variable \"" + name + "\" cannot be opened", name);
  const std::string klass = string_attribute(object.id, "MATLAB_class");
  const H5I_type_t kind = H5Iget_type(object.id);
  if (kind == H5I_GROUP) {
    info.klass = H5Aexists(object.id, "MATLAB_sparse") > 0 ? MatClass::kSparse
                 : klass.empty() || klass == "struct"       ? MatClass::kStruct
                                                            : class_from_name(klass);
    info.dims = {1, 1};
    return info;
  }
  if (kind != H5I_DATASET) throw MatError(MatErrorKind::kCorrupt, "the v7.3 .mat file is corrupt: \"" + name + "\" is not a variable", name);
  info.klass = class_from_name(klass);
  H5Id type(H5Dget_type(object.id), H5Tclose);
  info.complex = type && H5Tget_class(type.id) == H5T_COMPOUND;
  H5Id space(H5Dget_space(object.id), H5Sclose);
  const int rank = space ? H5Sget_simple_extent_ndims(space.id) : -1;
  if (rank < 0 || rank > 32) throw MatError(MatErrorKind::kCorrupt, "the v7.3 .mat file is corrupt: variable \"" + name + "\" has no valid size", name);
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space.id, dims.data(), nullptr);
  for (auto it = dims.rbegin(); it != dims.rend(); ++it) info.dims.push_back(static_cast<std::size_t>(*it));
  while (info.dims.size() < 2) info.dims.push_back(1);
  if (H5Aexists(object.id, "MATLAB_empty") > 0) info.dims.assign(info.dims.size(), 0);
  return info;
}
#endif

}  // namespace

struct MatReader::Handle {
  std::string_view bytes;
  bool swap = false;
  std::vector<V5Element> elements;  // v5: the element of each variable, in the order of variables_
#ifdef FFTUNE_HAVE_HDF5_HEADER
  hid_t h5 = -1;
#endif
  ~Handle() {
#ifdef FFTUNE_HAVE_HDF5_HEADER
    if (h5 >= 0) {
      std::lock_guard lock(matio_mutex());
      H5Fclose(h5);
    }
#endif
  }
};

MatReader::MatReader(std::string_view bytes) : handle_(std::make_unique<Handle>()) {
  version_ = check_header(bytes, handle_->swap);
  handle_->bytes = bytes;
  if (version_ == MatVersion::kV73) {
#ifdef FFTUNE_HAVE_HDF5_HEADER
    static constexpr char kHdf5Signature[] = "\x89HDF\r\n\x1a\n";
    if (bytes.size() < 512 + 8) {
      throw MatError(MatErrorKind::kTruncated, "the v7.3 .mat file is truncated: " + std::to_string(bytes.size()) +
                                                   " bytes end before its HDF5 superblock at byte 512");
    }
    if (bytes.substr(512, 8) != std::string_view(kHdf5Signature, 8)) {
      throw MatError(MatErrorKind::kCorrupt, "the v7.3 .mat file is corrupt: no HDF5 signature at byte 512");
    }
    TempFile file;
    file.write_all(bytes);
    file.close_fd();
    std::lock_guard lock(matio_mutex());
    prepare_matio_locked();
    // HDF5 refuses a truncated file (its superblock's end-of-file address lies beyond the end).
    handle_->h5 = H5Fopen(file.path().c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    file.unlink();  // HDF5 holds the open file; no name is left behind
    if (handle_->h5 < 0) throw MatError(MatErrorKind::kTruncated, "the v7.3 .mat file is truncated or corrupt: HDF5 cannot open it");
    std::vector<std::string> names;
    hsize_t index = 0;
    if (H5Literate(handle_->h5, H5_INDEX_NAME, H5_ITER_INC, &index, &collect_name, &names) < 0) {
      throw MatError(MatErrorKind::kCorrupt, "the v7.3 .mat file is corrupt: its variables cannot be listed");
    }
    for (const auto& name : names) variables_.push_back(v73_info(handle_->h5, name));
    return;
#else
    throw MatError(MatErrorKind::kUnsupported, "v7.3 (HDF5) .mat files need fftuned built with HDF5, which this one is not; save with -v7");
#endif
  }
  const auto* u = reinterpret_cast<const unsigned char*>(bytes.data());
  for (const V5Element& element : walk_v5_elements(bytes, handle_->swap)) {
    V5ArrayHeader header;
    bool parsed = false;
    if (element.compressed) {
      const std::string head = inflate_prefix(u + element.offset, element.nbytes, 8 + 4096 + 256);
      const auto* h = reinterpret_cast<const unsigned char*>(head.data());
      parsed = head.size() >= 8 && load_u32(h, handle_->swap) == 14 /*miMATRIX*/ &&
               parse_array_header(h + 8, head.size() - 8, handle_->swap, header);
    } else {
      parsed = parse_array_header(u + element.offset, element.nbytes, handle_->swap, header);
    }
    if (!parsed) {
      const std::string after = variables_.empty() ? "" : " (after \"" + variables_.back().name + "\")";
      throw MatError(MatErrorKind::kCorrupt, "the .mat file is corrupt: the header of variable " +
                                                 std::to_string(variables_.size() + 1) + after + " cannot be read");
    }
    if (header.name.empty()) continue;  // the subsystem data of MATLAB objects, not a variable
    MatVariableInfo info;
    info.name = std::move(header.name);
    info.klass = header.klass;
    info.complex = header.complex;
    info.dims = std::move(header.dims);
    variables_.push_back(std::move(info));
    handle_->elements.push_back(element);
  }
}

MatReader::~MatReader() = default;

const MatVariableInfo* MatReader::find(const std::string& name) const {
  for (const auto& v : variables_) {
    if (v.name == name) return &v;
  }
  return nullptr;
}

Eigen::MatrixXd MatReader::read_real_matrix(const std::string& name, std::size_t max_elements) const {
  const MatVariableInfo* info = find(name);
  if (!info) throw MatError(MatErrorKind::kCorrupt, "variable \"" + name + "\" is not in the file", name);
  if (!info->real_numeric()) {
    throw MatError(MatErrorKind::kWrongClass, "variable \"" + name + "\" is " + info->describe() + ", not a real numeric array", name);
  }
  if (info->dims.size() != 2) {
    throw MatError(MatErrorKind::kWrongClass, "variable \"" + name + "\" is " + info->describe() + ": more than 2 dimensions", name);
  }
  if (info->numel() > max_elements) {
    throw MatError(MatErrorKind::kTooLarge, "variable \"" + name + "\" is " + info->describe() + ": more than " +
                                                std::to_string(max_elements) + " elements", name);
  }
  const std::size_t rows = info->dims[0], cols = info->dims[1];
  Eigen::MatrixXd out(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
  const MatError corrupt(MatErrorKind::kCorrupt, "variable \"" + name + "\" cannot be read: its data is truncated or corrupt", name);

#ifdef FFTUNE_HAVE_HDF5_HEADER
  if (version_ == MatVersion::kV73) {
    if (rows * cols == 0) return out;
    std::lock_guard lock(matio_mutex());
    prepare_matio_locked();
    H5Id dataset(H5Dopen2(handle_->h5, name.c_str(), H5P_DEFAULT), H5Dclose);
    H5Id space(dataset ? H5Dget_space(dataset.id) : -1, H5Sclose);
    if (!dataset || !space || H5Sget_simple_extent_npoints(space.id) != static_cast<hssize_t>(rows * cols)) throw corrupt;
    // Data kept in other files (external storage, virtual datasets) names paths on this machine.
    H5Id create(H5Dget_create_plist(dataset.id), H5Pclose);
    if (!create || H5Pget_external_count(create.id) != 0 || H5Pget_layout(create.id) == H5D_VIRTUAL) {
      throw MatError(MatErrorKind::kWrongClass, "variable \"" + name + "\" keeps its data in another file, which is not read", name);
    }
    // HDF5 converts the stored integer or float type to double; its row-major [cols][rows] is
    // MATLAB's (and Eigen's) column-major rows × cols.
    if (H5Dread(dataset.id, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0) throw corrupt;
    return out;
  }
#endif

  const V5Element& element = handle_->elements.at(static_cast<std::size_t>(info - variables_.data()));
  const auto* u = reinterpret_cast<const unsigned char*>(handle_->bytes.data());
  if (element.compressed) {
    // At most 8 bytes per element (double, int64) plus the array's own header and name.
    switch (check_zlib_stream(u + element.offset, element.nbytes, info->numel() * 8 + (1 << 20))) {
      case Inflated::kWhole: break;
      case Inflated::kTooLarge:
        throw MatError(MatErrorKind::kCorrupt, "variable \"" + name + "\" is corrupt: it inflates to more than its size says", name);
      case Inflated::kCorrupt:
        throw MatError(MatErrorKind::kCorrupt, "variable \"" + name + "\" is corrupt: its compressed data does not inflate (zlib)", name);
    }
  }
  // The variable alone in a file of its own (the header, then its element), for matio to decode.
  std::string single(handle_->bytes.substr(0, kHeaderBytes));
  std::memset(single.data() + 116, 0, 8);  // no subsystem data offset
  single.append(handle_->bytes.substr(element.offset - 8, 8 + static_cast<std::size_t>(element.nbytes)));
  TempFile file;
  file.write_all(single);
  file.close_fd();
  std::lock_guard lock(matio_mutex());
  prepare_matio_locked();
  mat_t* mat = Mat_Open(file.path().c_str(), MAT_ACC_RDONLY);
  file.unlink();
  if (!mat) throw corrupt;
  VarPtr v(Mat_VarReadNext(mat));
  Mat_Close(mat);
  if (!v || class_of(*v) != info->klass || v->rank != 2 || v->dims[0] != rows || v->dims[1] != cols || v->isComplex) throw corrupt;
  if (rows * cols == 0) return out;
  if (!v->data || v->data_size <= 0 || v->nbytes < rows * cols * static_cast<std::size_t>(v->data_size)) throw corrupt;
  switch (v->class_type) {
    case MAT_C_DOUBLE: convert<double>(v->data, rows, cols, out); break;
    case MAT_C_SINGLE: convert<float>(v->data, rows, cols, out); break;
    case MAT_C_INT8: convert<std::int8_t>(v->data, rows, cols, out); break;
    case MAT_C_UINT8: convert<std::uint8_t>(v->data, rows, cols, out); break;
    case MAT_C_INT16: convert<std::int16_t>(v->data, rows, cols, out); break;
    case MAT_C_UINT16: convert<std::uint16_t>(v->data, rows, cols, out); break;
    case MAT_C_INT32: convert<std::int32_t>(v->data, rows, cols, out); break;
    case MAT_C_UINT32: convert<std::uint32_t>(v->data, rows, cols, out); break;
    case MAT_C_INT64: convert<std::int64_t>(v->data, rows, cols, out); break;
    case MAT_C_UINT64: convert<std::uint64_t>(v->data, rows, cols, out); break;
    default: throw MatError(MatErrorKind::kWrongClass, "variable \"" + name + "\" is not a real numeric array", name);
  }
  return out;
}

}  // namespace fftune::server::io
