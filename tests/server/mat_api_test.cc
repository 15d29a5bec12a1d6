// API tests of MATLAB .mat files in and out (trial upload, trial and job signal download) and of
// CSV uploads with a header row, against a real fftuned on loopback. Every fixture file is written
// and every download read with libmatio's own C API here, not with fftuned's server/io code, so
// the truth does not come from the code path under test.
#include <gtest/gtest.h>
#include <matio.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <functional>
#include <limits>
#include <random>
#include <sstream>
#include <vector>

#include "tests/server/daemon_fixture.h"

namespace fftune::testing {
namespace {

constexpr double kT = 2e-4;  // dai-double-mass
constexpr int kN = 400;

// ---- .mat files through matio directly ------------------------------------------------------

class MatFile {
 public:
  explicit MatFile(const std::string& dir, mat_ft version = MAT_FT_MAT5, matio_compression compression = MAT_COMPRESSION_ZLIB)
      : path_(dir + "/f" + std::to_string(counter_++) + ".mat"), compression_(compression) {
    mat_ = Mat_CreateVer(path_.c_str(), nullptr, version);
  }
  ~MatFile() {
    if (mat_) Mat_Close(mat_);
    std::remove(path_.c_str());
  }
  bool ok() const { return mat_ != nullptr; }

  MatFile& matrix(const std::string& name, std::size_t rows, std::size_t cols, std::vector<double> column_major) {
    std::size_t dims[2] = {rows, cols};
    write(Mat_VarCreate(name.c_str(), MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, column_major.data(), 0));
    return *this;
  }
  MatFile& column(const std::string& name, const std::vector<double>& v) { return matrix(name, v.size(), 1, v); }
  MatFile& row(const std::string& name, const std::vector<double>& v) { return matrix(name, 1, v.size(), v); }
  MatFile& scalar(const std::string& name, double x) { return matrix(name, 1, 1, {x}); }
  MatFile& single_row(const std::string& name, const std::vector<float>& v) {
    std::size_t dims[2] = {1, v.size()};
    std::vector<float> copy(v);
    write(Mat_VarCreate(name.c_str(), MAT_C_SINGLE, MAT_T_SINGLE, 2, dims, copy.data(), 0));
    return *this;
  }
  MatFile& int16_column(const std::string& name, const std::vector<std::int16_t>& v) {
    std::size_t dims[2] = {v.size(), 1};
    std::vector<std::int16_t> copy(v);
    write(Mat_VarCreate(name.c_str(), MAT_C_INT16, MAT_T_INT16, 2, dims, copy.data(), 0));
    return *this;
  }
  MatFile& text(const std::string& name, const std::string& s) {
    std::size_t dims[2] = {1, s.size()};
    std::string copy(s);
    write(Mat_VarCreate(name.c_str(), MAT_C_CHAR, MAT_T_UINT8, 2, dims, copy.data(), 0));
    return *this;
  }
  MatFile& logical(const std::string& name, std::size_t n) {
    std::size_t dims[2] = {n, 1};
    std::vector<std::uint8_t> v(n, 1);
    write(Mat_VarCreate(name.c_str(), MAT_C_UINT8, MAT_T_UINT8, 2, dims, v.data(), MAT_F_LOGICAL));
    return *this;
  }
  MatFile& complex(const std::string& name, std::size_t n) {
    std::size_t dims[2] = {n, 1};
    std::vector<double> re(n, 1.0), im(n, 0.5);
    mat_complex_split_t z{re.data(), im.data()};
    write(Mat_VarCreate(name.c_str(), MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, &z, MAT_F_COMPLEX));
    return *this;
  }
  MatFile& sparse(const std::string& name, std::size_t n) {
    std::size_t dims[2] = {n, 1};
    std::vector<mat_uint32_t> ir{0, 3}, jc{0, 2};
    std::vector<double> data{1.0, 2.0};
    mat_sparse_t s{};
    s.nzmax = 2;
    s.ir = ir.data();
    s.nir = 2;
    s.jc = jc.data();
    s.njc = 2;
    s.ndata = 2;
    s.data = data.data();
    write(Mat_VarCreate(name.c_str(), MAT_C_SPARSE, MAT_T_DOUBLE, 2, dims, &s, 0));
    return *this;
  }
  MatFile& cell(const std::string& name, std::size_t n) {
    std::size_t dims[2] = {1, 1};
    matvar_t* c = Mat_VarCreate(name.c_str(), MAT_C_CELL, MAT_T_CELL, 2, dims, nullptr, 0);
    std::size_t inner[2] = {n, 1};
    std::vector<double> v(n, 1.0);
    Mat_VarSetCell(c, 0, Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, inner, v.data(), 0));
    write(c);
    return *this;
  }
  MatFile& structure(const std::string& name, std::size_t n) {
    std::size_t dims[2] = {1, 1};
    const char* fields[] = {"values"};
    matvar_t* s = Mat_VarCreateStruct(name.c_str(), 2, dims, fields, 1);
    std::size_t inner[2] = {n, 1};
    std::vector<double> v(n, 1.0);
    Mat_VarSetStructFieldByName(s, "values", 0, Mat_VarCreate("values", MAT_C_DOUBLE, MAT_T_DOUBLE, 2, inner, v.data(), 0));
    write(s);
    return *this;
  }
  MatFile& array3(const std::string& name, std::size_t n) {
    std::size_t dims[3] = {n, 1, 2};
    std::vector<double> v(2 * n, 1.0);
    write(Mat_VarCreate(name.c_str(), MAT_C_DOUBLE, MAT_T_DOUBLE, 3, dims, v.data(), 0));
    return *this;
  }

  /// Closes the file and returns its bytes.
  std::string bytes() {
    Mat_Close(mat_);
    mat_ = nullptr;
    std::ifstream in(path_, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

 private:
  void write(matvar_t* v) {
    ASSERT_NE(v, nullptr);
    EXPECT_EQ(Mat_VarWrite(mat_, v, compression_), 0);
    Mat_VarFree(v);
  }
  static inline int counter_ = 0;
  std::string path_;
  matio_compression compression_;
  mat_t* mat_ = nullptr;
};

/// A downloaded .mat file read back with matio: variable → (rows, cols, column-major doubles) or text.
struct ReadBack {
  struct Var {
    std::size_t rows = 0, cols = 0;
    matio_classes klass = MAT_C_EMPTY;
    matio_compression compression = MAT_COMPRESSION_NONE;
    std::vector<double> values;
    std::string text;
  };
  std::map<std::string, Var> vars;
  mat_ft version = MAT_FT_UNDEFINED;
  bool opened = false;
};

ReadBack read_back(const std::string& dir, const std::string& bytes) {
  ReadBack out;
  const std::string path = dir + "/download.mat";
  {
    std::ofstream f(path, std::ios::binary);
    f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  mat_t* mat = Mat_Open(path.c_str(), MAT_ACC_RDONLY);
  if (!mat) return out;
  out.opened = true;
  out.version = Mat_GetVersion(mat);
  while (matvar_t* info = Mat_VarReadNextInfo(mat)) {
    matvar_t* v = Mat_VarRead(mat, info->name);
    ReadBack::Var r;
    r.compression = info->compression;
    Mat_VarFree(info);
    if (!v) continue;
    r.klass = v->class_type;
    r.rows = v->dims[0];
    r.cols = v->dims[1];
    if (v->class_type == MAT_C_DOUBLE && v->data) {
      const auto* p = static_cast<const double*>(v->data);
      r.values.assign(p, p + r.rows * r.cols);
    } else if (v->class_type == MAT_C_CHAR && v->data) {
      r.text.assign(static_cast<const char*>(v->data), r.rows * r.cols);
    }
    out.vars[v->name] = r;
    Mat_VarFree(v);
  }
  Mat_Close(mat);
  std::remove(path.c_str());
  return out;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

std::string detail(const httplib::Result& r) { return r ? body_json(r).value("detail", std::string()) : std::string(); }

/// Awkward doubles: subnormals, −0, thirds, large and tiny magnitudes.
std::vector<double> awkward(int n, double scale, int seed) {
  std::mt19937_64 rng(static_cast<std::uint64_t>(seed));
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> v(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) v[static_cast<std::size_t>(k)] = scale * u(rng) / 3.0;
  v[1] = -0.0;
  v[2] = 4.9e-324;  // smallest subnormal
  v[3] = scale * 1e-300;
  v[4] = 1.0 / 3.0;
  return v;
}

// ---- the fixture ----------------------------------------------------------------------------

class MatApi : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    daemon_ = new Daemon("--max-samples 200000");
    char tmpl[] = "/tmp/fftune-mat-test-XXXXXX";
    dir_ = mkdtemp(tmpl);
    axis_ = body_json(daemon_->post_json("/api/v1/axes", {{"name", "x stage"}, {"preset", "dai-double-mass"}}))["id"];
    pkm_ = body_json(daemon_->post_json("/api/v1/axes", {{"name", "pkm"}, {"preset", "bristow-pkm"}}))["id"];
    std::vector<double> position(kN);
    for (int k = 0; k < kN; ++k) position[static_cast<std::size_t>(k)] = 1e-3 * std::sin(0.01 * k);
    ref_ = body_json(daemon_->post_json("/api/v1/references",
                                        {{"name", "short"}, {"sample_time", kT}, {"kind", "samples"}, {"position", position}}))["id"];
  }
  static void TearDownTestSuite() {
    delete daemon_;
    daemon_ = nullptr;
    std::system(("rm -rf '" + dir_ + "'").c_str());
  }
  const Daemon& d() const { return *daemon_; }
  static std::string axis_path(int axis, const std::string& tail) { return "/api/v1/axes/" + std::to_string(axis) + tail; }
  int trial_count(int axis) const { return body_json(d().get(axis_path(axis, "/trials")))["total"]; }
  httplib::Result upload(const std::string& bytes, const std::string& query = "", int axis = 0) const {
    return d().post(axis_path(axis ? axis : axis_, "/trials") + query, bytes, "application/x-matlab-data");
  }
  /// A valid file (e, y, u_fb and Ts of the reference's length) with `tweak` applied before closing.
  std::string file_with(const std::function<void(MatFile&)>& tweak) const {
    MatFile f(dir_);
    tweak(f);
    return f.bytes();
  }
  /// Expects a 400 naming `field` whose detail contains `text`, and no trial stored.
  void expect_refused(const httplib::Result& r, const std::string& field, const std::string& text, int status = 400) const {
    EXPECT_TRUE(is_problem(r, status, field)) << text;
    EXPECT_NE(detail(r).find(text), std::string::npos) << "detail: " << detail(r) << "\nwanted: " << text;
  }

  static Daemon* daemon_;
  static std::string dir_;
  static int axis_, pkm_, ref_;
};
Daemon* MatApi::daemon_ = nullptr;
std::string MatApi::dir_;
int MatApi::axis_ = 0;
int MatApi::pkm_ = 0;
int MatApi::ref_ = 0;

// ---- round trip -----------------------------------------------------------------------------

TEST_F(MatApi, UploadedFileDownloadsBackBitExact) {
  const auto e = awkward(kN, 1e-6, 1), y = awkward(kN, 1e-3, 2), uff = awkward(kN, 10.0, 3), ufb = awkward(kN, 5.0, 4);
  MatFile f(dir_);
  f.column("e", e).column("y", y).column("u_ff", uff).column("u_fb", ufb).scalar("Ts", kT);
  const int before = trial_count(axis_);
  const auto r = upload(f.bytes(), "?reference_id=" + std::to_string(ref_));
  ASSERT_EQ(r->status, 201) << r->body;
  EXPECT_EQ(trial_count(axis_), before + 1);
  const Json t = body_json(r);
  EXPECT_EQ(t["source"], "lab");
  EXPECT_EQ(t["length"], kN);
  const std::string id = std::to_string(t["id"].get<int>());

  const auto down = d().get("/api/v1/trials/" + id + "/signals?format=mat");
  ASSERT_EQ(down->status, 200) << down->body;
  EXPECT_EQ(down->get_header_value("Content-Type"), "application/x-matlab-data");
  EXPECT_NE(down->get_header_value("Content-Disposition").find("trial-" + id + ".mat"), std::string::npos);
  const ReadBack m = read_back(dir_, down->body);
  ASSERT_TRUE(m.opened);
  EXPECT_EQ(m.version, MAT_FT_MAT5);
  const std::map<std::string, const std::vector<double>*> uploaded{{"e", &e}, {"y", &y}, {"u_ff", &uff}, {"u_fb", &ufb}};
  for (const auto& [name, values] : uploaded) {
    ASSERT_TRUE(m.vars.count(name)) << name;
    const auto& v = m.vars.at(name);
    EXPECT_EQ(v.compression, MAT_COMPRESSION_ZLIB) << name;
    ASSERT_EQ(v.rows, static_cast<std::size_t>(kN));
    ASSERT_EQ(v.cols, 1u);
    for (int k = 0; k < kN; ++k) ASSERT_TRUE(same_bits(v.values[k], (*values)[k])) << name << "(" << k + 1 << ")";
  }
  // r from the reference, the time vector, the sample time and the record's identity.
  const Json ref = body_json(d().get("/api/v1/references/" + std::to_string(ref_) + "/signals"));
  ASSERT_TRUE(m.vars.count("r"));
  for (int k = 0; k < kN; ++k) ASSERT_TRUE(same_bits(m.vars.at("r").values[k], ref["position"][k].get<double>()));
  ASSERT_TRUE(m.vars.count("Ts") && m.vars.count("t"));
  EXPECT_TRUE(same_bits(m.vars.at("Ts").values.at(0), kT));
  EXPECT_EQ(m.vars.at("t").values.at(3), 3 * kT);
  EXPECT_EQ(m.vars.at("trial_id").values.at(0), t["id"].get<double>());
  EXPECT_EQ(m.vars.at("axis_id").values.at(0), axis_);
  EXPECT_EQ(m.vars.at("reference_id").values.at(0), ref_);
  EXPECT_EQ(m.vars.at("axis_name").text, "x stage");
  EXPECT_EQ(m.vars.at("source").text, "lab");
  EXPECT_EQ(m.vars.at("created_at").text, t["created_at"].get<std::string>());

  // The same by Accept; and the downloaded file uploads again as it is.
  const auto by_accept = d().get("/api/v1/trials/" + id + "/signals", {{"Accept", "application/x-matlab-data"}});
  ASSERT_EQ(by_accept->status, 200);
  EXPECT_EQ(read_back(dir_, by_accept->body).vars.at("e").values, m.vars.at("e").values);
  const auto again = upload(down->body, "?reference_id=" + std::to_string(ref_));
  ASSERT_EQ(again->status, 201) << again->body;
  const Json back = body_json(d().get("/api/v1/trials/" + std::to_string(body_json(again)["id"].get<int>()) + "/signals"));
  for (int k = 0; k < kN; ++k) ASSERT_TRUE(same_bits(back["e"][k].get<double>(), e[static_cast<std::size_t>(k)]));
}

TEST_F(MatApi, UncompressedV6FilesAndRowVectorsAreRead) {
  MatFile f(dir_, MAT_FT_MAT5, MAT_COMPRESSION_NONE);
  const auto e = awkward(kN, 1e-6, 5);
  f.row("e", e).scalar("dt", kT);
  const auto r = upload(f.bytes(), "?reference_id=" + std::to_string(ref_));
  ASSERT_EQ(r->status, 201) << r->body;
  const Json back = body_json(d().get("/api/v1/trials/" + std::to_string(body_json(r)["id"].get<int>()) + "/signals"));
  for (int k = 0; k < kN; ++k) ASSERT_TRUE(same_bits(back["e"][k].get<double>(), e[static_cast<std::size_t>(k)]));
}

TEST_F(MatApi, LabFileWithItsOwnNamesUploadsThroughMap) {
  // What a lab's logging script writes: its own names, single and int16 classes, row vectors,
  // unrelated variables of other classes beside them.
  std::vector<double> err(kN), pos(kN);
  std::vector<float> uff(kN);
  std::vector<std::int16_t> dac(kN);
  for (int k = 0; k < kN; ++k) {
    err[k] = 1e-7 * std::cos(0.05 * k);
    pos[k] = 1e-3 * std::sin(0.01 * k);
    uff[k] = static_cast<float>(0.1 * k) / 7.0f;
    dac[k] = static_cast<std::int16_t>(k * 37 - 5000);
  }
  MatFile f(dir_);
  f.text("operator", "jdoe").row("err_x", err).column("pos_x", pos).single_row("uff_x", uff).int16_column("dac_x", dac);
  f.structure("meta", 3).scalar("Ts", kT).cell("notes", 2);
  const auto r = upload(f.bytes(), "?map=e:err_x,y:pos_x&map=u_ff:uff_x,u_fb:dac_x&applied=%7B%22run%22%3A%227%22%7D");
  ASSERT_EQ(r->status, 201) << r->body;
  const Json t = body_json(r);
  EXPECT_EQ(t["applied"]["run"], "7");
  const Json back = body_json(d().get("/api/v1/trials/" + std::to_string(t["id"].get<int>()) + "/signals"));
  for (int k = 0; k < kN; ++k) {
    ASSERT_TRUE(same_bits(back["e"][k].get<double>(), err[k]));
    ASSERT_TRUE(same_bits(back["y"][k].get<double>(), pos[k]));
    ASSERT_EQ(back["u_ff"][k].get<double>(), static_cast<double>(uff[k]));  // single → double is exact
    ASSERT_EQ(back["u_fb"][k].get<double>(), static_cast<double>(dac[k]));
    ASSERT_EQ(back["r"][k].get<double>(), pos[k] + err[k]);  // no reference: r = y + e
  }
}

TEST_F(MatApi, V73FileIsReadWhenMatioHasHdf5) {
  MatFile f(dir_, MAT_FT_MAT73);
  if (!f.ok()) {
    // Not this build (Debian's matio has HDF5); what a client would then get is a 415 naming v7.3.
    GTEST_SKIP() << "this matio cannot write v7.3 files";
  }
  const auto e = awkward(kN, 1e-6, 6), y = awkward(kN, 1e-3, 7);
  f.column("e", e).column("y", y).scalar("Ts", kT);
  const std::string bytes = f.bytes();
  ASSERT_EQ(bytes.substr(512, 4), "\x89HDF");
  const int before = trial_count(axis_);
  const auto r = upload(bytes);
  ASSERT_EQ(r->status, 201) << r->body;
  const Json back = body_json(d().get("/api/v1/trials/" + std::to_string(body_json(r)["id"].get<int>()) + "/signals"));
  for (int k = 0; k < kN; ++k) {
    ASSERT_TRUE(same_bits(back["e"][k].get<double>(), e[static_cast<std::size_t>(k)]));
    ASSERT_TRUE(same_bits(back["y"][k].get<double>(), y[static_cast<std::size_t>(k)]));
  }
  // A v7.3 file cut short is refused like a v5 one.
  for (std::size_t cut : {std::size_t{200}, std::size_t{600}, bytes.size() / 2, bytes.size() - 1}) {
    const auto bad = upload(bytes.substr(0, cut));
    EXPECT_TRUE(is_problem(bad, 400, "mat")) << "cut at " << cut;
    EXPECT_NE(detail(bad).find("7.3"), std::string::npos) << detail(bad);
  }
  // Classes and sizes come from the HDF5 objects as MATLAB writes them.
  for (const auto& [write_e, what] : std::vector<std::pair<std::function<void(MatFile&)>, std::string>>{
           {[](MatFile& g) { g.text("e", "not a signal"); }, "1×12 char"},
           {[](MatFile& g) { g.cell("e", kN); }, "1×1 cell"},
           {[](MatFile& g) { g.structure("e", kN); }, "1×1 struct"},
           {[](MatFile& g) { g.complex("e", kN); }, "400×1 complex double"},
           {[](MatFile& g) { g.matrix("e", kN / 2, 2, std::vector<double>(kN, 0.0)); }, "200×2 double; the axis needs a real numeric vector"}}) {
    MatFile g(dir_, MAT_FT_MAT73);
    write_e(g);
    g.column("y", std::vector<double>(kN, 0.0));
    expect_refused(upload(g.bytes()), "mat.e", "variable \"e\" is " + what);
  }
  EXPECT_EQ(trial_count(axis_), before + 1);
}

TEST_F(MatApi, OctetStreamWithFormatMatIsAMatUpload) {
  const std::string bytes = file_with([](MatFile& f) { f.column("e", std::vector<double>(kN, 1e-6)).column("y", std::vector<double>(kN, 0.0)); });
  EXPECT_EQ(d().post(axis_path(axis_, "/trials?format=mat"), bytes, "application/octet-stream")->status, 201);
  EXPECT_TRUE(is_problem(d().post(axis_path(axis_, "/trials"), bytes, "application/octet-stream"), 415, "content-type"));
  EXPECT_TRUE(is_problem(d().post(axis_path(axis_, "/trials"), bytes, "image/png"), 415, "content-type"));
}

// ---- refused files: nothing stored, the variable named --------------------------------------

TEST_F(MatApi, MissingVariableIsNamedWithTheFilesVariables) {
  const int before = trial_count(axis_);
  const std::string bytes = file_with([](MatFile& f) {
    f.column("err_x", std::vector<double>(kN, 1e-6)).column("pos_x", std::vector<double>(kN, 0.0)).scalar("Ts", kT);
  });
  expect_refused(upload(bytes), "mat.e", "variable \"e\" is missing; the file has: err_x, pos_x, Ts");
  expect_refused(upload(bytes, "?map=e:err_y"), "mat.err_y", "variable \"err_y\" is missing (map gives it for e); the file has: err_x, pos_x, Ts");
  expect_refused(upload(bytes, "?map=e:err_x,u_ff:uff_x"), "mat.uff_x", "variable \"uff_x\" is missing (map gives it for u_ff)");
  expect_refused(upload(file_with([](MatFile&) {})), "mat.e", "variable \"e\" is missing; the file has no variables");
  expect_refused(upload(file_with([](MatFile& f) { f.column("E", std::vector<double>(kN, 1e-6)); })), "mat.e",
                 "variable \"e\" is missing; the file has: E (names are case-sensitive: \"E\" is not \"e\"; ?map=e:E)");
  // No reference and neither r nor y: the reference is unknown.
  expect_refused(upload(file_with([](MatFile& f) { f.column("e", std::vector<double>(kN, 1e-6)); })), "reference_id", "reference is unknown");
  EXPECT_EQ(trial_count(axis_), before);
}

TEST_F(MatApi, WrongClassesAreRefusedNamingClassAndVariable) {
  const int before = trial_count(axis_);
  const std::vector<std::pair<std::function<void(MatFile&)>, std::string>> cases{
      {[](MatFile& f) { f.text("e", "not a signal"); }, "1×12 char"},
      {[](MatFile& f) { f.cell("e", kN); }, "1×1 cell, not a real numeric vector"},
      {[](MatFile& f) { f.structure("e", kN); }, "1×1 struct"},
      {[](MatFile& f) { f.complex("e", kN); }, "400×1 complex double, not a real numeric vector (N×1 or 1×N); a signal must be real"},
      {[](MatFile& f) { f.sparse("e", kN); }, "400×1 sparse, not a real numeric vector (N×1 or 1×N); store it full (full(x))"},
      {[](MatFile& f) { f.logical("e", kN); }, "400×1 logical"},
      {[](MatFile& f) { f.array3("e", kN); }, "400×1×2 double"},
  };
  for (const auto& [write_e, what] : cases) {
    const std::string bytes = file_with([&](MatFile& f) {
      write_e(f);
      f.column("y", std::vector<double>(kN, 0.0));
    });
    expect_refused(upload(bytes), "mat.e", "variable \"e\" is " + what);
  }
  // The same through a map names the file's variable and the signal.
  const std::string mapped = file_with([](MatFile& f) { f.text("err_x", "abc").column("y", std::vector<double>(kN, 0.0)); });
  expect_refused(upload(mapped, "?map=e:err_x"), "mat.err_x", "variable \"err_x\" (e) is 1×3 char");
  // Ts must be a real positive scalar.
  const std::string ts_text = file_with([](MatFile& f) { f.column("e", std::vector<double>(kN, 0.0)).column("y", std::vector<double>(kN, 0.0)).text("Ts", "2e-4"); });
  expect_refused(upload(ts_text), "mat.Ts", "variable \"Ts\" is 1×4 char");
  EXPECT_EQ(trial_count(axis_), before);
}

TEST_F(MatApi, WrongShapesAndLengthsAreRefused) {
  const int before = trial_count(axis_);
  const std::vector<double> zeros(kN, 0.0);
  // A matrix on a single-channel axis.
  expect_refused(upload(file_with([&](MatFile& f) { f.matrix("e", kN / 2, 2, zeros).column("y", zeros); })), "mat.e",
                 "variable \"e\" is 200×2 double; the axis needs a real numeric vector (N×1 or 1×N) for e");
  // y shorter than e.
  expect_refused(upload(file_with([&](MatFile& f) { f.column("e", zeros).column("y", std::vector<double>(kN - 1, 0.0)); })), "mat.y",
                 "variable \"y\" has 399 samples but \"e\" has 400");
  // e not as long as the reference.
  expect_refused(upload(file_with([&](MatFile& f) { f.column("e", std::vector<double>(kN + 1, 0.0)); }), "?reference_id=" + std::to_string(ref_)),
                 "mat.e", "variable \"e\" has 401 samples but reference " + std::to_string(ref_) + " has 400");
  // Empty.
  expect_refused(upload(file_with([&](MatFile& f) { f.matrix("e", 0, 0, {}).column("y", zeros); })), "mat.e", "variable \"e\" is empty");
  // A time vector that does not step by the axis's sample time.
  std::vector<double> t(kN);
  for (int k = 0; k < kN; ++k) t[k] = k * 1e-3;
  expect_refused(upload(file_with([&](MatFile& f) { f.column("e", zeros).column("y", zeros).column("t", t); })), "mat.t",
                 "does not step by the axis sample time");
  EXPECT_EQ(trial_count(axis_), before);
}

TEST_F(MatApi, NonFiniteValuesAreNamedWithTheirMatlabIndex) {
  const int before = trial_count(axis_);
  std::vector<double> e(kN, 0.0), y(kN, 0.0);
  e[16] = std::numeric_limits<double>::quiet_NaN();
  expect_refused(upload(file_with([&](MatFile& f) { f.column("e", e).column("y", y); })), "mat.e",
                 "variable \"e\" has a non-finite value (NaN) at e(17)");
  e[16] = 0.0;
  y[kN - 1] = -std::numeric_limits<double>::infinity();
  expect_refused(upload(file_with([&](MatFile& f) { f.column("e", e).row("pos", y); }), "?map=y:pos"), "mat.pos",
                 "variable \"pos\" (y) has a non-finite value (-Inf) at pos(400)");
  EXPECT_EQ(trial_count(axis_), before);
}

TEST_F(MatApi, SampleTimeIsCheckedAgainstTheAxis) {
  const int before = trial_count(axis_);
  const std::vector<double> zeros(kN, 0.0);
  expect_refused(upload(file_with([&](MatFile& f) { f.column("e", zeros).column("y", zeros).scalar("Ts", 1e-3); })), "mat.Ts",
                 "variable \"Ts\" says the sample time is 0.001 s but axis " + std::to_string(axis_) + " samples at 0.0002 s");
  expect_refused(upload(file_with([&](MatFile& f) { f.column("e", zeros).column("y", zeros).scalar("dt", 5e-4); })), "mat.dt",
                 "variable \"dt\" says the sample time is 0.0005 s");
  expect_refused(upload(file_with([&](MatFile& f) { f.column("e", zeros).column("y", zeros).scalar("Ts", -kT); })), "mat.Ts", "must be a sample time > 0");
  expect_refused(upload(file_with([&](MatFile& f) { f.column("e", zeros).column("y", zeros).scalar("period", 1e-3); }), "?map=Ts:period"),
                 "mat.period", "variable \"period\" says the sample time is 0.001 s");
  EXPECT_EQ(trial_count(axis_), before);
  // Within single precision of the axis's it is the same sample time.
  EXPECT_EQ(upload(file_with([&](MatFile& f) { f.column("e", zeros).column("y", zeros).scalar("Ts", static_cast<float>(kT)); }))->status, 201);
}

TEST_F(MatApi, TruncatedFilesAreRefusedAtEveryCut) {
  const std::vector<double> e = awkward(kN, 1e-6, 8), y = awkward(kN, 1e-3, 9);
  const int before = trial_count(axis_);
  for (matio_compression compression : {MAT_COMPRESSION_ZLIB, MAT_COMPRESSION_NONE}) {
    MatFile f(dir_, MAT_FT_MAT5, compression);
    f.column("e", e).column("y", y).scalar("Ts", kT);
    const std::string whole = f.bytes();
    std::vector<std::size_t> cuts{0, 1, 60, 127, 129, 131, 136, 200, whole.size() / 3, whole.size() / 2, whole.size() - 9, whole.size() - 1};
    for (std::size_t cut : cuts) {
      const auto r = upload(whole.substr(0, cut));
      ASSERT_TRUE(r) << "cut at " << cut;
      EXPECT_TRUE(is_problem(r, 400, "mat")) << "cut at " << cut << " of " << whole.size();
      const std::string text = detail(r);
      EXPECT_TRUE(text.find("truncated") != std::string::npos || text.find("not a MATLAB .mat file") != std::string::npos)
          << "cut at " << cut << ": " << text;
    }
    EXPECT_EQ(upload(whole)->status, 201);
    // Cut right after the header: a whole file without variables, judged by what it lacks.
    expect_refused(upload(whole.substr(0, 128)), "mat.e", "variable \"e\" is missing; the file has no variables");
  }
  EXPECT_EQ(trial_count(axis_), before + 2);
  EXPECT_EQ(d().get("/api/v1/health")->status, 200);
}

TEST_F(MatApi, CorruptedFilesNeverCrashTheDaemon) {
  // Seeded byte flips over valid files (compressed v7, uncompressed v6, v7.3): each answer is a
  // 201 or a 4xx, never a 5xx, and the daemon stays up. (HDF5 1.10 reads freed memory on some of
  // the v7.3 ones; fftuned reads every file in a child process.)
  std::vector<std::string> files;
  for (auto [version, compression] : {std::pair{MAT_FT_MAT5, MAT_COMPRESSION_ZLIB}, std::pair{MAT_FT_MAT5, MAT_COMPRESSION_NONE},
                                      std::pair{MAT_FT_MAT73, MAT_COMPRESSION_NONE}}) {
    MatFile f(dir_, version, compression);
    if (!f.ok()) continue;
    f.column("e", awkward(kN, 1e-6, 10)).column("y", awkward(kN, 1e-3, 11)).scalar("Ts", kT).cell("notes", 3).structure("meta", 2);
    files.push_back(f.bytes());
  }
  std::mt19937 rng(42);
  int accepted = 0, refused = 0;
  for (const std::string& whole : files) {
    for (int i = 0; i < 60; ++i) {
      std::string spoiled = whole;
      std::uniform_int_distribution<std::size_t> at(i % 2 == 0 ? 120 : 128, spoiled.size() - 1);
      for (int j = 0; j < 1 + i % 4; ++j) spoiled[at(rng)] = static_cast<char>(rng());
      const auto r = upload(spoiled);
      ASSERT_TRUE(r) << "flip set " << i << ": no answer\n" << d().log().substr(0, 2000);
      EXPECT_TRUE(r->status == 201 || (r->status >= 400 && r->status < 500)) << "flip set " << i << ": " << r->status << " " << r->body;
      (r->status == 201 ? accepted : refused) += 1;
    }
  }
  EXPECT_GT(refused, 0);
  EXPECT_EQ(d().get("/api/v1/health")->status, 200);
  RecordProperty("accepted", accepted);
  RecordProperty("refused", refused);
}

TEST_F(MatApi, FilesTheFuzzersFoundAreRefusedWithA400) {
  // The inputs fuzz_mat and fuzz_mat_v73 (fuzz/mat_fuzz.cc) stopped on, one file each under
  // fuzz/regressions/: the v7.3 ones make HDF5 1.10 read out of bounds or freed memory, follow
  // wild or null pointers, ask for allocations of exabytes, or leak (AddressSanitizer in the
  // fuzzer); the child process the daemon reads them in isolates that, and the upload is a 400
  // like that of any other damaged file. The trial count stays as it was.
  const std::filesystem::path root = std::filesystem::path(FFTUNE_SOURCE_DIR) / "fuzz" / "regressions";
  const int before = trial_count(axis_);
  int files = 0;
  for (const char* target : {"mat", "mat_v73"}) {
    if (!std::filesystem::is_directory(root / target)) continue;
    for (const auto& entry : std::filesystem::directory_iterator(root / target)) {
      std::ifstream in(entry.path(), std::ios::binary);
      const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      const auto r = upload(bytes);
      ASSERT_TRUE(r) << entry.path() << ": no answer\n" << d().log().substr(0, 2000);
      EXPECT_EQ(r->status, 400) << entry.path() << ": " << r->body;
      EXPECT_EQ(d().get("/api/v1/health")->status, 200) << entry.path();
      ++files;
    }
  }
  EXPECT_GE(files, 2);
  EXPECT_EQ(trial_count(axis_), before);
}

TEST_F(MatApi, HostileSizesAreRefusedOrIgnoredWithoutHanging) {
  // An uncompressed v6 file whose first variable is a 1×1 cell: its dimensions are the int32 at
  // byte 160 (header 128, tag 8, flags 16, dimensions tag 8). Declared as 2³¹−1 cells, it once
  // hung matio's directory walk; the upload must take e and ignore the cell.
  const auto patched = [](std::string bytes, std::size_t at, std::uint32_t value) {
    std::memcpy(bytes.data() + at, &value, 4);
    return bytes;
  };
  MatFile f(dir_, MAT_FT_MAT5, MAT_COMPRESSION_NONE);
  f.cell("c", 1).column("e", std::vector<double>(kN, 1e-6)).column("y", std::vector<double>(kN, 0.0));
  const std::string bytes = f.bytes();
  std::uint32_t rows = 0;
  std::memcpy(&rows, bytes.data() + 160, 4);
  ASSERT_EQ(rows, 1u);
  const auto r = upload(patched(bytes, 160, 0x7fffffff));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 201) << r->body;
  // A signal that claims 2³¹−1 samples is refused by its size, before anything is read.
  MatFile g(dir_, MAT_FT_MAT5, MAT_COMPRESSION_NONE);
  g.column("e", std::vector<double>(kN, 1e-6)).column("y", std::vector<double>(kN, 0.0));
  expect_refused(upload(patched(g.bytes(), 160, 0x7fffffff)), "mat.e", "variable \"e\" has 2147483647 samples, more than the limit");
}

TEST_F(MatApi, OtherBodiesAreNotMatFiles) {
  const int before = trial_count(axis_);
  expect_refused(upload("t,e\n0,1\n"), "mat", "not a MATLAB .mat file");
  expect_refused(upload(std::string(4096, '\x5a')), "mat", "not a MATLAB .mat file");
  std::string other_version = file_with([](MatFile& f) { f.column("e", std::vector<double>(kN, 0.0)); });
  other_version[126] = 'X';
  expect_refused(upload(other_version), "mat", "not a MATLAB v5, v7 or v7.3 .mat file");
  MatFile v4(dir_, MAT_FT_MAT4);
  if (v4.ok()) {
    v4.column("e", std::vector<double>(kN, 0.0));
    expect_refused(upload(v4.bytes()), "mat", "the body looks like a MATLAB v4 .mat file, which is not read: save it with -v7");
  }
  EXPECT_EQ(trial_count(axis_), before);
}

TEST_F(MatApi, BadQueryParametersAreRefused) {
  const std::string bytes = file_with([](MatFile& f) { f.column("e", std::vector<double>(kN, 0.0)).column("y", std::vector<double>(kN, 0.0)); });
  const int before = trial_count(axis_);
  EXPECT_TRUE(is_problem(upload(bytes, "?maps=e:err"), 400, "maps"));
  expect_refused(upload(bytes, "?map=q:err"), "map", "unknown signal 'q'");
  expect_refused(upload(bytes, "?map=e-err"), "map", "not signal:variable");
  expect_refused(upload(bytes, "?map=e:1abc"), "map", "not a MATLAB variable name");
  expect_refused(upload(bytes, "?map=e:a,e:b"), "map", "signal e is mapped twice");
  expect_refused(upload(bytes, "?map=e:a,y:a"), "map", "variable a is mapped to two signals");
  EXPECT_TRUE(is_problem(upload(bytes, "?applied=notjson"), 400, "applied"));
  EXPECT_TRUE(is_problem(upload(bytes, "?reference_id=x"), 400, "reference_id"));
  EXPECT_TRUE(is_problem(upload(bytes, "?reference_id=987654"), 422, "reference_id"));
  EXPECT_TRUE(is_problem(d().get("/api/v1/trials/1/signals?format=xml"), 400, "format"));
  EXPECT_EQ(trial_count(axis_), before);
}

TEST_F(MatApi, MimoAxisTakesNByChannelsMatrices) {
  // bristow-pkm: 3 inputs, 3 outputs at 4 kHz.
  constexpr int n = 300, channels = 3;
  std::vector<double> e(n * channels), y(n * channels), ufb(n * channels);
  for (int c = 0; c < channels; ++c) {
    for (int k = 0; k < n; ++k) {
      e[c * n + k] = 1e-8 * (c + 1) * std::sin(0.1 * k);
      y[c * n + k] = 1e-5 * (c + 1) * std::cos(0.02 * k);
      ufb[c * n + k] = 0.1 * c - 1e-3 * k;
    }
  }
  const int before = trial_count(pkm_);
  const std::string bytes = file_with([&](MatFile& f) { f.matrix("e", n, channels, e).matrix("y", n, channels, y).matrix("u_fb", n, channels, ufb).scalar("Ts", 2.5e-4); });
  const auto r = upload(bytes, "", pkm_);
  ASSERT_EQ(r->status, 201) << r->body;
  const Json t = body_json(r);
  ASSERT_TRUE(t["metrics"]["rms"].is_array());
  EXPECT_EQ(t["metrics"]["rms"].size(), 3u);
  const Json back = body_json(d().get("/api/v1/trials/" + std::to_string(t["id"].get<int>()) + "/signals"));
  for (int c = 0; c < channels; ++c) {
    for (int k = 0; k < n; ++k) {
      ASSERT_TRUE(same_bits(back["e"][c][k].get<double>(), e[c * n + k])) << "e(" << k + 1 << "," << c + 1 << ")";
      ASSERT_TRUE(same_bits(back["u_fb"][c][k].get<double>(), ufb[c * n + k]));
    }
  }
  // Downloaded as N×3 matrices.
  const ReadBack m = read_back(dir_, d().get("/api/v1/trials/" + std::to_string(t["id"].get<int>()) + "/signals?format=mat")->body);
  ASSERT_TRUE(m.vars.count("e"));
  EXPECT_EQ(m.vars.at("e").rows, static_cast<std::size_t>(n));
  EXPECT_EQ(m.vars.at("e").cols, 3u);
  for (int i = 0; i < n * channels; ++i) ASSERT_TRUE(same_bits(m.vars.at("e").values[i], e[i]));
  // Channels as rows, a vector, the wrong channel count: refused with the shape named.
  std::vector<double> transposed(n * channels);
  for (int c = 0; c < channels; ++c)
    for (int k = 0; k < n; ++k) transposed[k * channels + c] = e[c * n + k];
  expect_refused(upload(file_with([&](MatFile& f) { f.matrix("e", channels, n, transposed).matrix("y", n, channels, y); }), "", pkm_), "mat.e",
                 "variable \"e\" is 3×300 double; the axis needs a real numeric N×3 matrix for e (one column per channel: transpose it, e.')");
  expect_refused(upload(file_with([&](MatFile& f) { f.column("e", std::vector<double>(n, 0.0)).matrix("y", n, channels, y); }), "", pkm_), "mat.e",
                 "the axis needs a real numeric N×3 matrix");
  EXPECT_EQ(trial_count(pkm_), before + 1);
}

// ---- job result signals ---------------------------------------------------------------------

TEST_F(MatApi, JobSignalsDownloadAsCsvAndMat) {
  std::vector<double> x(kN), target(kN);
  for (int k = 0; k < kN; ++k) {
    x[k] = std::sin(0.03 * k) * std::exp(-0.002 * k);
    target[k] = 1e-7 * x[k];
  }
  const auto submitted = d().post_json("/api/v1/jobs", {{"kind", "deltaf_search"},
                                                        {"params", {{"target", target}, {"input", x}, {"sample_time", kT}, {"d", {0, 1}}, {"m", {0, 1}}, {"n", {0, 1}}}}});
  ASSERT_EQ(submitted->status, 202) << submitted->body;
  const std::string id = std::to_string(body_json(submitted)["id"].get<int>());
  const Json job = body_json(d().get("/api/v1/jobs/" + id + "?wait=60"));
  ASSERT_EQ(job["status"], "succeeded") << job.dump();
  ASSERT_FALSE(job["signals"].empty());
  const std::string name = job["signals"][0];
  const Json values = body_json(d().get("/api/v1/jobs/" + id + "/signals/" + name));

  const auto csv = d().get("/api/v1/jobs/" + id + "/signals/" + name + "?format=csv");
  ASSERT_EQ(csv->status, 200);
  EXPECT_EQ(csv->get_header_value("Content-Type"), "text/csv");
  EXPECT_EQ(csv->body.substr(0, csv->body.find('\n')), "t," + name);
  // Row 3: t = 2·T and the value, both in round-trip form.
  std::istringstream lines(csv->body);
  std::string line;
  for (int i = 0; i < 4; ++i) std::getline(lines, line);
  EXPECT_EQ(std::stod(line.substr(0, line.find(','))), 2 * kT);
  EXPECT_EQ(std::stod(line.substr(line.find(',') + 1)), values["values"][2].get<double>());

  const auto mat = d().get("/api/v1/jobs/" + id + "/signals/" + name, {{"Accept", "application/x-matlab-data"}});
  ASSERT_EQ(mat->status, 200);
  EXPECT_EQ(mat->get_header_value("Content-Type"), "application/x-matlab-data");
  const ReadBack m = read_back(dir_, mat->body);
  ASSERT_TRUE(m.vars.count(name)) << name;
  ASSERT_EQ(m.vars.at(name).values.size(), values["values"].size());
  for (std::size_t k = 0; k < values["values"].size(); ++k) ASSERT_TRUE(same_bits(m.vars.at(name).values[k], values["values"][k].get<double>()));
  EXPECT_TRUE(same_bits(m.vars.at("Ts").values.at(0), kT));
  EXPECT_EQ(m.vars.at("job_id").values.at(0), std::stod(id));
  EXPECT_EQ(m.vars.at("job_kind").text, "deltaf_search");
  EXPECT_EQ(m.vars.at("signal_name").text, name);
  EXPECT_TRUE(is_problem(d().get("/api/v1/jobs/" + id + "/signals/" + name + "?format=xls"), 400, "format"));
}

// ---- CSV with a header row ------------------------------------------------------------------

class MatCsvHeader : public MatApi {};

TEST_F(MatCsvHeader, HeaderRowNamesTheColumnsInAnyOrder) {
  std::string csv = "u_fb, \"e\",t,y,u_ff\n";
  for (int k = 0; k < kN; ++k) {
    csv += std::to_string(0.5 * k) + "," + std::to_string(1e-6 * (k % 5)) + "," + std::to_string(k * kT) + "," + std::to_string(1e-3 * k) + ",0.25\n";
  }
  const auto r = d().post(axis_path(axis_, "/trials?reference_id=" + std::to_string(ref_) + "&applied=%7B%22run%22%3A3%7D"), "\xEF\xBB\xBF" + csv, "text/csv");
  ASSERT_EQ(r->status, 201) << r->body;
  EXPECT_EQ(body_json(r)["applied"]["run"], 3);
  const Json back = body_json(d().get("/api/v1/trials/" + std::to_string(body_json(r)["id"].get<int>()) + "/signals"));
  EXPECT_EQ(back["u_fb"][4].get<double>(), 2.0);
  EXPECT_EQ(back["e"][3].get<double>(), std::stod(std::to_string(3e-6)));
  EXPECT_EQ(back["u_ff"][7].get<double>(), 0.25);
}

TEST_F(MatCsvHeader, ErrorsNameTheColumnAndTheLine) {
  const int before = trial_count(axis_);
  const auto post = [&](const std::string& csv, const std::string& query = "") { return d().post(axis_path(axis_, "/trials" + query), csv, "text/csv"); };
  expect_refused(post("0,1e-6,0\n0.0002,2e-6,0\n"), "csv.header", "the first line must be a header row naming the columns");
  expect_refused(post("t;e;y\n0;1;2\n"), "csv.header", "semicolons");
  expect_refused(post("t,e,y\n0,1e-6,0\n0.0002,x,0\n"), "csv", "line 3, column 2 (e): not a finite number: 'x'");
  expect_refused(post("t,e,y\n0,1e-6,0\n0.0002,2e-6\n"), "csv", "line 3 has 2 cells, the header 3 (t, e, y)");
  expect_refused(post("t,e,pos\n0,1,2\n"), "csv.header", "unknown column 'pos' (column 3)");
  expect_refused(post("t,e,y,e\n0,1,2,3\n"), "csv.header", "column e is given twice");
  expect_refused(post("t,e,,y\n0,1,2,3\n"), "csv.header", "column 3 of the header row has no name");
  expect_refused(post("t,e,t\n0,1,2\n"), "csv.header", "column t is given twice");
  expect_refused(post("t,e,y\n0,1,2\n1,1,2\n"), "csv.t", "column t is not sampled at the axis sample time");
  expect_refused(post("t,e_99999999999,y\n0,1,2\n"), "csv.header", "unknown column 'e_99999999999'");
  expect_refused(post("e,y\n1,2\n", "?map=e:x"), "map", "unknown query parameter");
  EXPECT_EQ(trial_count(axis_), before);
}

}  // namespace
}  // namespace fftune::testing

namespace fftune::testing {
namespace {

// The lab-stage session routes take the same files as the trial upload: an ILC iteration and a
// tuning task uploaded as .mat are learned from, with the lab's own names through ?map=.
TEST_F(MatApi, LabSessionsLearnFromMatUploads) {
  const auto e = awkward(kN, 1e-6, 11), y = awkward(kN, 1e-3, 12), ufb = awkward(kN, 5.0, 13);
  MatFile f(dir_);
  f.column("err", e).column("pos", y).column("u_fb", ufb).scalar("Ts", kT);
  const std::string bytes = f.bytes();

  const Json ilc = body_json(d().post_json(axis_path(axis_, "/ilc-sessions"), {{"reference_id", ref_}, {"stage", "lab"}, {"u_limit", 2000.0}}));
  ASSERT_TRUE(ilc.contains("id")) << ilc.dump();
  const std::string ilc_path = "/api/v1/ilc-sessions/" + std::to_string(ilc["id"].get<int>());
  auto r = d().post(ilc_path + "/trials", bytes, "application/x-matlab-data");
  EXPECT_TRUE(is_problem(r, 400, "mat.e")) << r->body;  // "e" is called "err" in this file
  EXPECT_EQ(body_json(d().get(ilc_path))["iteration"], 0);
  r = d().post(ilc_path + "/trials?map=e:err,y:pos", bytes, "application/x-matlab-data");
  EXPECT_TRUE(is_problem(r, 400, "u_ff")) << r->body;  // it must say what it applied
  r = d().post(ilc_path + "/trials?map=e:err,y:pos&feedforward_id=ilc-" + std::to_string(ilc["id"].get<int>()) + "-0", bytes, "application/x-matlab-data");
  ASSERT_EQ(r->status, 200) << r->body;  // the session after the step, as for JSON and CSV uploads
  EXPECT_EQ(body_json(d().get(ilc_path))["iteration"], 1);

  const Json tuning = body_json(d().post_json(axis_path(axis_, "/tuning-sessions"), {{"stage", "lab"}, {"u_limit", 2000.0}}));
  ASSERT_TRUE(tuning.contains("id")) << tuning.dump();
  const std::string tuning_path = "/api/v1/tuning-sessions/" + std::to_string(tuning["id"].get<int>());
  r = d().post(tuning_path + "/trials?map=e:err,y:pos", bytes, "application/x-matlab-data");
  EXPECT_TRUE(is_problem(r, 400, "reference_id")) << r->body;  // the reference is named in the query
  r = d().post(tuning_path + "/trials?map=e:err,y:pos&reference_id=" + std::to_string(ref_) + "&feedforward_id=tuning-" +
                   std::to_string(tuning["id"].get<int>()) + "-0-" + std::to_string(ref_),
               bytes, "application/x-matlab-data");
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(body_json(d().get(tuning_path))["iteration"], 1);
}

}  // namespace
}  // namespace fftune::testing
