// Writes the seed corpus of fuzz_mat and fuzz_mat_v73 (fuzz/corpus/mat/) with matio, as MATLAB
// would save small trials: v7 (compressed), v6 (uncompressed) and v7.3 (HDF5) files holding what
// an upload reads (e, y, u_fb, Ts as double, single and int16) and what it must refuse or skip
// (char, logical, complex, a cell, a struct, a 3-D array). Run by hand after changing it:
//   ninja -C build/fuzz fuzz_make_mat_seeds && build/fuzz/fuzz/fuzz_make_mat_seeds fuzz/corpus/mat
#include <matio.h>

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace {

constexpr std::size_t kSamples = 8;

class File {
 public:
  File(const std::string& path, mat_ft version, matio_compression compression) : compression_(compression) {
    mat_ = Mat_CreateVer(path.c_str(), nullptr, version);
    if (!mat_) std::fprintf(stderr, "cannot create %s\n", path.c_str());
  }
  ~File() {
    if (mat_) Mat_Close(mat_);
  }
  File(const File&) = delete;
  File& operator=(const File&) = delete;
  bool ok() const { return mat_ != nullptr; }

  void column(const char* name, double scale) {
    std::vector<double> v(kSamples);
    for (std::size_t k = 0; k < kSamples; ++k) v[k] = scale * static_cast<double>(k * k);
    std::size_t dims[2] = {kSamples, 1};
    write(Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, v.data(), 0));
  }
  void scalar(const char* name, double x) {
    std::size_t dims[2] = {1, 1};
    write(Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, &x, 0));
  }
  void single_row(const char* name) {
    std::vector<float> v(kSamples, 0.25f);
    std::size_t dims[2] = {1, kSamples};
    write(Mat_VarCreate(name, MAT_C_SINGLE, MAT_T_SINGLE, 2, dims, v.data(), 0));
  }
  void int16_channels(const char* name) {
    std::vector<std::int16_t> v(kSamples * 2);
    for (std::size_t k = 0; k < v.size(); ++k) v[k] = static_cast<std::int16_t>(k) - 5;
    std::size_t dims[2] = {kSamples, 2};
    write(Mat_VarCreate(name, MAT_C_INT16, MAT_T_INT16, 2, dims, v.data(), 0));
  }
  void text(const char* name, const std::string& s) {
    std::size_t dims[2] = {1, s.size()};
    std::string copy = s;
    write(Mat_VarCreate(name, MAT_C_CHAR, MAT_T_UINT8, 2, dims, copy.data(), 0));
  }
  void logical(const char* name) {
    std::vector<std::uint8_t> v = {1, 0, 1};
    std::size_t dims[2] = {3, 1};
    write(Mat_VarCreate(name, MAT_C_UINT8, MAT_T_UINT8, 2, dims, v.data(), MAT_F_LOGICAL));
  }
  void complex_column(const char* name) {
    std::vector<double> re(3, 1.0), im(3, -1.0);
    mat_complex_split_t z{re.data(), im.data()};
    std::size_t dims[2] = {3, 1};
    write(Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, &z, MAT_F_COMPLEX));
  }
  void cell(const char* name) {
    std::size_t dims[2] = {1, 2}, inner[2] = {2, 1};
    matvar_t* c = Mat_VarCreate(name, MAT_C_CELL, MAT_T_CELL, 2, dims, nullptr, 0);
    double a[2] = {1, 2};
    Mat_VarSetCell(c, 0, Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, inner, a, 0));
    std::size_t tdims[2] = {1, 2};
    char t[2] = {'o', 'k'};
    Mat_VarSetCell(c, 1, Mat_VarCreate(nullptr, MAT_C_CHAR, MAT_T_UINT8, 2, tdims, t, 0));
    write(c);
  }
  void structure(const char* name) {
    const char* fields[] = {"values", "unit"};
    std::size_t dims[2] = {1, 1}, inner[2] = {2, 1}, udims[2] = {1, 1};
    matvar_t* s = Mat_VarCreateStruct(name, 2, dims, fields, 2);
    double v[2] = {3, 4};
    char u[1] = {'m'};
    Mat_VarSetStructFieldByName(s, "values", 0, Mat_VarCreate("values", MAT_C_DOUBLE, MAT_T_DOUBLE, 2, inner, v, 0));
    Mat_VarSetStructFieldByName(s, "unit", 0, Mat_VarCreate("unit", MAT_C_CHAR, MAT_T_UINT8, 2, udims, u, 0));
    write(s);
  }
  void cube(const char* name) {
    std::vector<double> v(8, 0.5);
    std::size_t dims[3] = {2, 2, 2};
    write(Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 3, dims, v.data(), 0));
  }

 private:
  void write(matvar_t* v) {
    if (v && mat_) Mat_VarWrite(mat_, v, compression_);
    if (v) Mat_VarFree(v);
  }
  mat_t* mat_ = nullptr;
  matio_compression compression_;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s DIR\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  struct Form {
    const char* suffix;
    mat_ft version;
    matio_compression compression;
  };
  const Form forms[] = {{"v7", MAT_FT_MAT5, MAT_COMPRESSION_ZLIB},
                        {"v6", MAT_FT_MAT5, MAT_COMPRESSION_NONE},
                        {"v73", MAT_FT_MAT73, MAT_COMPRESSION_NONE}};
  int failures = 0;
  for (const Form& f : forms) {
    {  // A trial as an upload reads it: e, y, u_fb and the sample time.
      File t(dir + "/trial_" + f.suffix + ".mat", f.version, f.compression);
      failures += !t.ok();
      t.column("e", 1e-9);
      t.column("y", 1e-6);
      t.column("u_fb", 0.1);
      t.scalar("Ts", 2e-4);
    }
    {  // Other numeric classes and layouts: single row, int16 with two channels.
      File t(dir + "/classes_" + f.suffix + ".mat", f.version, f.compression);
      failures += !t.ok();
      t.single_row("e");
      t.int16_channels("u_fb");
      t.scalar("dt", 2e-4);
    }
    {  // What an upload refuses or skips.
      File t(dir + "/others_" + f.suffix + ".mat", f.version, f.compression);
      failures += !t.ok();
      t.text("note", "run 7");
      t.logical("mask");
      t.complex_column("z");
      t.cell("c");
      t.structure("s");
      t.cube("q");
      t.column("e", 1e-9);
    }
  }
  return failures == 0 ? 0 : 1;
}
