// Controller export (server/io/controller_export.*, GET /api/v1/controllers/{id}/export): the C file
// is compiled with the system's C compiler (cc -std=c99 -Wall -Wextra -pedantic -Werror) and run on
// references fed sample by sample, their last sample held; the .mat file is loaded by GNU Octave.
// Truths: the feedforward computed independently of the streaming form (the basis on the planned
// derivatives, ΔF's polynomials by DeltaFModel::apply and model inverses by PreviewFilter::apply on
// the held reference), and POST /controllers/{id}/feedforward of a real fftuned; the .mat checked
// by Octave's own filter() on the exported num/den, and a section loop written here in Octave.
#include <gtest/gtest.h>
#include <unsupported/Eigen/FFT>
#include "core/lti/sos.h"
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/ff/basis.h"
#include "core/ff/controller.h"
#include "core/inversion/approximate_inverse.h"
#include "core/lti/interconnect.h"
#include "core/presets/presets.h"
#include "core/signal/filter.h"
#include "core/trajectory/fourth_order.h"
#include "core/trajectory/reference.h"
#include "core/trajectory/triangle.h"
#include "server/io/controller_export.h"
#include "server/json/controller_json.h"
#include "storage/repository.h"
#include "tests/core/plant_family/plant_family.h"
#include "tests/server/daemon_fixture.h"
#include "tests/server/json_schema_check.h"

namespace fftune::testing {
namespace {

namespace io = fftune::server::io;

// ---- compiling and running the C file --------------------------------------------------------

std::string make_temp_dir() {
  char tmpl[] = "/tmp/fftune-export-XXXXXX";
  const char* d = mkdtemp(tmpl);
  return d ? d : "/tmp";
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

int shell(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// The driver: includes the exported file, runs it over the rows of its input (d[0..4] per line)
// twice with a reset between, prints u per step; "pass 2" must repeat "pass 1" (the reset).
constexpr const char* kDriver = R"(#include <stdio.h>
#include "controller.c"
int main(int argc, char **argv)
{
    int pass;
    if (argc != 3) return 2;
    for (pass = 0; pass < 2; ++pass) {
        FILE *in = fopen(argv[1], "r");
        FILE *out = fopen(argv[2], pass == 0 ? "w" : "a");
        fftune_ff s;
        double d[5];
        if (!in || !out) return 3;
        fftune_ff_reset(&s);
        while (fscanf(in, "%lf %lf %lf %lf %lf", &d[0], &d[1], &d[2], &d[3], &d[4]) == 5) fprintf(out, "%.17g\n", fftune_ff_step(&s, d));
        fclose(in);
        fclose(out);
    }
    return FFTUNE_FF_PREVIEW >= 0 ? 0 : 4;
}
)";

class CProgram {
 public:
  /// Compiles `source` (as controller.c, alone and with the driver). ok() false with the
  /// compiler's output in error() otherwise.
  explicit CProgram(const std::string& source) : dir_(make_temp_dir()) {
    write_file(dir_ + "/controller.c", source);
    write_file(dir_ + "/driver.c", kDriver);
    const std::string flags = "-std=c99 -Wall -Wextra -pedantic -Werror";
    ok_ = shell("cd " + dir_ + " && cc " + flags + " -c controller.c -o controller.o > cc.log 2>&1") == 0 &&
          shell("cd " + dir_ + " && cc " + flags + " -O2 driver.c -o driver >> cc.log 2>&1") == 0;
    error_ = read_file(dir_ + "/cc.log");
  }
  ~CProgram() { std::filesystem::remove_all(dir_); }
  bool ok() const { return ok_; }
  const std::string& error() const { return error_; }

  /// Steps 0 … rows − 1 on d (rows × 5); returns what each step returned (checking the second pass).
  std::vector<double> run(const Eigen::MatrixXd& d) const {
    std::ostringstream in;
    in.precision(17);
    for (Eigen::Index i = 0; i < d.rows(); ++i) in << d(i, 0) << ' ' << d(i, 1) << ' ' << d(i, 2) << ' ' << d(i, 3) << ' ' << d(i, 4) << '\n';
    write_file(dir_ + "/in.txt", in.str());
    EXPECT_EQ(shell("cd " + dir_ + " && ./driver in.txt out.txt"), 0);
    std::ifstream out(dir_ + "/out.txt");
    std::vector<double> all;
    for (double x; out >> x;) all.push_back(x);
    EXPECT_EQ(all.size(), static_cast<std::size_t>(2 * d.rows()));
    if (all.size() != static_cast<std::size_t>(2 * d.rows())) return {};
    const std::vector<double> first(all.begin(), all.begin() + d.rows()), second(all.begin() + d.rows(), all.end());
    EXPECT_EQ(first, second) << "fftune_ff_reset does not restart the filter";
    return first;
  }

 private:
  std::string dir_;
  bool ok_ = false;
  std::string error_;
};

/// The reference as the target feeds it: rows i = 0 … N − 1 + P of (d_0 … d_4), the last row held.
Eigen::MatrixXd held_rows(const Reference& r, int preview) {
  const Eigen::Index N = r.length();
  Eigen::MatrixXd d(N + preview, 5);
  for (int k = 0; k < 5; ++k) {
    const Eigen::VectorXd x = r.derivative(k).channel(0);
    d.col(k).head(N) = x;
    d.col(k).tail(preview).setConstant(x(N - 1));
  }
  return d;
}

/// What the C file gives for u_ff(0 … N − 1): the steps' values from step P on. The first P are
/// u_ff before sample 0: 0 for a reference at rest over its first P samples.
Eigen::VectorXd c_feedforward(const CProgram& program, const Reference& r, int preview, bool starts_at_rest) {
  const std::vector<double> steps = program.run(held_rows(r, preview));
  if (steps.size() != static_cast<std::size_t>(r.length() + preview)) return Eigen::VectorXd::Zero(r.length());
  for (int i = 0; i < preview && starts_at_rest; ++i) EXPECT_EQ(steps[static_cast<std::size_t>(i)], 0.0) << "step " << i << " is before sample 0";
  return Eigen::Map<const Eigen::VectorXd>(steps.data() + preview, r.length());
}

double relative_difference(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

int preview_define(const std::string& source) {
  const std::string key = "#define FFTUNE_FF_PREVIEW ";
  const auto at = source.find(key);
  return at == std::string::npos ? -1 : std::stoi(source.substr(at + key.size()));
}

// ---- the controllers (core values), one of each kind --------------------------------------------

constexpr double kDaiT = 2e-4, kFengT = 1e-4;

// The ΔF the pipeline stores on dai-double-mass (d = 7, m = 15, n = 1).
DeltaFModel pipeline_deltaf() {
  DeltaFModel d;
  d.d = 7;
  d.b.resize(16);
  d.b << -1.1492317223922473e-09, 2.473694918266353e-09, -1.4579299752371455e-08, 2.340023046635832e-08, -7.670908687440641e-08,
      3.229579584663439e-07, -1.1065445103198603e-07, 6.805633386192656e-07, -2.597679043743912e-06, 2.69410705009678e-06,
      -1.2444517137047661e-06, 4.537504643963546e-07, -1.6128293951253195e-07, 5.6215843416585254e-08, -1.8502412855322192e-08,
      4.945891198042515e-09;
  d.a = Eigen::Vector2d(1.0, -0.9997633279291048);
  d.sample_time_s = kDaiT;
  return d;
}

DeltaFModel deltaf(int d, Eigen::VectorXd b, Eigen::VectorXd a, DeltaFInput input) {
  DeltaFModel m;
  m.d = d;
  m.b = std::move(b);
  m.a = std::move(a);
  m.input = input;
  m.sample_time_s = kDaiT;
  return m;
}

struct Case {
  std::string label;
  FeedforwardController controller;
  bool on_dai;  ///< else feng-piezo
};

const Eigen::Vector3d kDaiTheta(25.0, 0.01, 2.16e-6);

std::vector<Case> cases() {
  const AxisModel feng = feng_piezo();
  const Zpk plant = siso_zpk(feng.plant);
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::VectorXd learned(triangle_reference({0.1, 2e-6, 2, 0.01, 0.0}, kFengT).length());
  for (Eigen::Index k = 0; k < learned.size(); ++k) learned(k) = 0.3 * std::sin(0.01 * static_cast<double>(k)) + 0.01 * g(rng);
  std::vector<Case> c;
  c.push_back({"basis", FeedforwardController::basis(BasisSpec{}, kDaiTheta, kDaiT), true});
  c.push_back({"basis+deltaf d=7", FeedforwardController::basis_deltaf(BasisSpec{}, kDaiTheta, pipeline_deltaf()), true});
  c.push_back({"basis+deltaf d=0",
               FeedforwardController::basis_deltaf(BasisSpec{}, kDaiTheta, deltaf(0, Eigen::Vector2d(1e-7, -0.5e-7), Eigen::Vector2d(1.0, -0.6), DeltaFInput::kSnap)),
               true});
  c.push_back({"basis+deltaf d=-3",
               FeedforwardController::basis_deltaf(BasisSpec{}, kDaiTheta,
                                                   deltaf(-3, Eigen::Vector3d(0.4, 0.2, -0.3), Eigen::Vector3d(1.0, -1.2, 0.5), DeltaFInput::kAcceleration)),
               true});
  c.push_back({"iv_basis",
               FeedforwardController::iv_basis({BasisTerm::kPosition, BasisTerm::kVelocity, BasisTerm::kAcceleration, BasisTerm::kJerk},
                                               Eigen::Vector4d(2e5, 30.0, 1e-3, 1e-7), kFengT),
               false});
  c.push_back({"mdi", FeedforwardController::mdi(MdiController{mdi_model_part(feng.plant), Eigen::Vector4d(1e6, 2e6, -1e6, 0.5e6)}), false});
  c.push_back({"zpetc", FeedforwardController::model_inverse("zpetc", zpetc(plant)), false});
  c.push_back({"zmetc", FeedforwardController::model_inverse("zmetc", zmetc(plant)), false});
  c.push_back({"nmpzitc", FeedforwardController::model_inverse("nmpzitc", nmpzitc(plant)), false});
  c.push_back({"ilc_signal", FeedforwardController::ilc_signal(Signal(learned, kFengT)), false});
  return c;
}

// References that end in motion or right at its end, so that the last P samples matter.
Reference dai_reference() { return plan_fourth_order({0.06, 0.6, 30, 2000, 6e6, 0.01, 0.0}, kDaiT).reference; }
Reference feng_reference() { return triangle_reference({0.1, 2e-6, 2, 0.01, 0.0}, kFengT); }
// A sine cut at an arbitrary phase: still moving at the end.
Reference moving_reference(double T, Eigen::Index N, double amplitude) {
  Eigen::VectorXd p(N);
  for (Eigen::Index k = 0; k < N; ++k) p(k) = amplitude * (1.0 - std::cos(2.0 * M_PI * 7.0 * static_cast<double>(k) * T));
  return reference_from_samples(p, T);
}

// The feedforward from the controller's definition, not from the streaming form: the basis on the
// planned derivatives, ΔF by DeltaFModel::apply and a model inverse by PreviewFilter::apply, each on
// the reference with its last sample held for the preview's samples; `forced_zeros`: without the
// held samples, what POST /feedforward computed before (zeros over the last d or p samples).
Eigen::VectorXd definition_feedforward(const FeedforwardController& c, const Reference& r, bool forced_zeros = false) {
  const Eigen::Index N = r.length();
  auto held = [&](const Signal& x, int extra) {
    if (forced_zeros || extra <= 0) return x;
    Eigen::VectorXd v(N + extra);
    v.head(N) = x.channel(0);
    v.tail(extra).setConstant(x.channel(0)(N - 1));
    return Signal(v, x.sample_time_s());
  };
  if (c.signal()) return c.signal()->channel(0);
  if (c.mdi_part()) return c.mdi_part()->feedforward(r.position).channel(0);
  if (const auto& f = c.inverse()) return f->apply(held(r.position, f->preview_steps())).channel(0).head(N);
  Eigen::VectorXd u = basis_regressor(r, c.basis_spec(), 0) * c.coefficients();
  if (const auto& d = c.deltaf()) u += d->apply(held(r.derivative(d->input == DeltaFInput::kSnap ? 4 : 2), d->d)).channel(0).head(N);
  return u;
}

int expected_preview(const FeedforwardController& c) {
  if (c.deltaf()) return std::max(0, c.deltaf()->d);
  if (c.inverse()) return c.inverse()->preview_steps();
  return 0;
}

TEST(ControllerExport, CFileReproducesFeedforwardOfEveryKindToRounding) {
  for (const Case& k : cases()) {
    SCOPED_TRACE(k.label);
    const std::string source = io::controller_c_source(k.controller, {1, k.label, "axis", k.on_dai ? "N" : "V", "m", "fftune test"});
    ASSERT_EQ(preview_define(source), expected_preview(k.controller));
    const CProgram program(source);
    ASSERT_TRUE(program.ok()) << program.error() << "\n" << source.substr(0, 3000);
    const std::vector<Reference> references =
        k.controller.signal() ? std::vector<Reference>{feng_reference()}
        : k.on_dai            ? std::vector<Reference>{dai_reference(), moving_reference(kDaiT, 1500, 0.01)}
                              : std::vector<Reference>{feng_reference(), moving_reference(kFengT, 2500, 1e-6)};
    for (std::size_t i = 0; i < references.size(); ++i) {
      const Reference& r = references[i];
      const int P = preview_define(source);
      const Eigen::VectorXd endpoint = k.controller.feedforward(r).channel(0);
      const Eigen::VectorXd c = c_feedforward(program, r, P, i == 0);
      ASSERT_GT(endpoint.cwiseAbs().maxCoeff(), 0.0);
      const double agreement = relative_difference(c, endpoint);
      EXPECT_LE(agreement, 1e-9) << "reference " << i;
      // The endpoint's computation against the definition on the held reference.
      const double definition = relative_difference(endpoint, definition_feedforward(k.controller, r));
      EXPECT_LE(definition, 1e-9) << "reference " << i;
      // On these references the old forced zeros would have been caught: they differ from the C file.
      if (P > 0) {
        EXPECT_GT(relative_difference(c, definition_feedforward(k.controller, r, true)), 1e-6) << "reference " << i;
      }
      std::cout << "[ measured ] " << k.label << ", reference " << i << " (N = " << r.length() << ", P = " << P
                << "): C vs feedforward " << agreement << ", feedforward vs definition " << definition << " (of max |u_ff|)\n";
    }
  }
}

TEST(ControllerExport, CFileIsAsciiWithTheInterfaceAndNoLibraryCalls) {
  for (const Case& k : cases()) {
    SCOPED_TRACE(k.label);
    const std::string source =
        io::controller_c_source(k.controller, {7, "na*/me ?" "?/ with \"quotes\"\nand a line", "x", "N", "m", "fftune test"});
    for (char ch : source) ASSERT_TRUE(ch == '\n' || (ch >= 0x20 && ch < 0x7F)) << "byte " << static_cast<int>(static_cast<unsigned char>(ch));
    EXPECT_EQ(source.find("#include"), std::string::npos);
    EXPECT_EQ(source.find("malloc"), std::string::npos);
    EXPECT_NE(source.find("} fftune_ff;"), std::string::npos);
    EXPECT_NE(source.find("void fftune_ff_reset(fftune_ff *s)"), std::string::npos);
    EXPECT_NE(source.find("double fftune_ff_step(fftune_ff *s, const double d[5])"), std::string::npos);
    // The comment cannot be closed early by the name.
    EXPECT_EQ(source.find("*/"), source.find(" */\n") + 1);
    EXPECT_NE(source.find("\"na* /me ? ?/ with \"quotes\"\n * and a line\""), std::string::npos) << source.substr(0, 300);
    EXPECT_TRUE(CProgram(source).ok());
  }
}

TEST(ControllerExport, AnUnstableModelInverseIsRefusedWithTheReason) {
  // G with a pole on the unit circle (what ZMETC makes of a plant zero exactly on it).
  Eigen::VectorXcd poles(2), zeros(1);
  poles << 1.0, 0.5;
  zeros << 0.2;
  const FeedforwardController c =
      FeedforwardController::model_inverse("zmetc", PreviewFilter(Zpk(zeros, poles, 2.0, TimeBase::discrete(kFengT)), 2));
  try {
    io::controller_c_source(c, {});
    FAIL() << "exported";
  } catch (const io::ExportRefused& e) {
    EXPECT_NE(std::string(e.what()).find("|z| = 1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("zmetc"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(io::streaming_form_json(c, {})["stable"].get<bool>());
}

// The generated loop of tests/core/plant_family seed 122 (a 361 kg mass-spring-damper, mode
// 77 Hz, static gain 1.2e-8 m/N, at 96.9 µs under integral control + low-pass by Tustin): the
// factored form of its NMPZITC inverse, which the daemon computes in state space, misses the
// realization by 2.2e-4 pointwise (found by scanning seeds 1 … 236: 8 such inverses). Against the
// filter's peak gain the sections built from it are within 1e-10, yet on the loop's own move
// their output is 10.6 % off, because the move's energy sits where the inverse's gain is far
// below its peak. The truth here is independent of both forms: u_ff by FFT, the realization's
// frequency response times the spectrum of the zero-padded move (2^17 bins). The state space
// agrees with it (5.8e-5 of max |u_ff|, the FFT's own wrap-around); the sections do not, and the
// C export is refused naming the factored form.
TEST(ControllerExport, AnInverseWhoseFactoredFormIsApproximateIsRefusedForC) {
  const testing::GeneratedLoop loop = testing::build_loop(testing::draw_loop(122));
  ASSERT_TRUE(loop.kept);
  const StateSpace tc = loop_systems(loop.plant, loop.feedback).complementary;
  const FeedforwardController c = FeedforwardController::model_inverse("nmpzitc", nmpzitc(tc));
  const PreviewFilter& inv = *c.inverse();
  ASSERT_GT(inv.factored_form_error(), 1e-6) << "the premise";
  const StreamingFeedforward f = streaming_form(c);
  EXPECT_GT(f.form_error(), io::kMaxFormError);
  EXPECT_DOUBLE_EQ(io::streaming_form_json(c, {})["form_error"].get<double>(), f.form_error());
  try {
    io::controller_c_source(c, {});
    FAIL() << "exported";
  } catch (const io::ExportRefused& e) {
    EXPECT_NE(std::string(e.what()).find("factored"), std::string::npos) << e.what();
  }
  // G alone on the zero-padded move (causal, no preview), three ways.
  const double T = loop.spec.sample_time_s;
  const Eigen::Index N = loop.reference.length(), L = Eigen::Index{1} << 17;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(L);
  x.head(N) = loop.reference.position.channel(0);
  Eigen::FFT<double> fft;
  Eigen::VectorXcd X;
  fft.fwd(X, x);
  Eigen::VectorXd bins(L / 2 + 1);
  for (Eigen::Index k = 0; k <= L / 2; ++k) bins(k) = static_cast<double>(k) / (static_cast<double>(L) * T);
  const Eigen::VectorXcd H = inv.realization().frequency_response_siso(bins);
  Eigen::VectorXcd Y(L);
  for (Eigen::Index k = 0; k < L; ++k) Y(k) = X(k) * (k <= L / 2 ? H(k) : std::conj(H(L - k)));
  Eigen::VectorXd truth;
  fft.inv(truth, Y);
  const Eigen::VectorXd by_state_space = filter_causal(inv.realization(), Signal(x, T)).channel(0);
  const Eigen::VectorXd by_sections = sos_filter(f.paths.at(0).filter, x);
  const auto off = [&](const Eigen::VectorXd& u) { return (u - truth).head(N).cwiseAbs().maxCoeff() / truth.head(N).cwiseAbs().maxCoeff(); };
  std::cout << "[ measured ] seed 122 nmpzitc: form error " << f.form_error() << "; against the FFT: state space " << off(by_state_space)
            << ", sections " << off(by_sections) << " of max |u_ff|\n";
  EXPECT_LT(off(by_state_space), 1e-3);
  EXPECT_GT(off(by_sections), 1e-2);
  // A well-scaled inverse exports: feng-piezo's ZPETC (form error 2.5e-7 pointwise, measured).
  const AxisModel feng = feng_piezo();
  const FeedforwardController good = FeedforwardController::model_inverse("zpetc", zpetc(loop_systems(feng.plant, feng.feedback).complementary));
  EXPECT_LT(streaming_form(good).form_error(), io::kMaxFormError);
  EXPECT_NO_THROW(io::controller_c_source(good, {}));
}

// ---- through fftuned ------------------------------------------------------------------------------

std::vector<double> doubles(const Json& a) { return a.get<std::vector<double>>(); }

class ControllerExportApiTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(make_temp_dir());
    daemon_ = new Daemon("--workers 2", *dir_);
    auto create = [](const std::string& path, const Json& body) -> int {
      const auto r = daemon_->post_json(path, body);
      EXPECT_TRUE(r && r->status == 201) << path << ": " << (r ? r->body : "no response");
      return body_json(r).value("id", 0);
    };
    dai_ = create("/api/v1/axes", {{"name", "dai"}, {"preset", "dai-double-mass"}});
    feng_ = create("/api/v1/axes", {{"name", "feng"}, {"preset", "feng-piezo"}});
    auto samples = [&](const std::string& name, const Reference& r) {
      const Eigen::VectorXd p = r.position.channel(0);
      return create("/api/v1/references",
                    {{"name", name}, {"kind", "samples"}, {"sample_time", r.sample_time_s()}, {"position", std::vector<double>(p.data(), p.data() + p.size())}});
    };
    (*references_)["dai_end"] = create("/api/v1/references", {{"name", "ends at the end of the move"}, {"sample_time", kDaiT}, {"kind", "fourth_order"},
                                                              {"distance", 0.06}, {"velocity", 0.6}, {"acceleration", 30.0}, {"jerk", 2000.0},
                                                              {"snap", 6e6}, {"lead_in", 0.01}, {"dwell", 0.0}});
    (*references_)["dai_moving"] = samples("dai, still moving", moving_reference(kDaiT, 1500, 0.01));
    (*references_)["feng_end"] = create("/api/v1/references", {{"name", "triangle"}, {"sample_time", kFengT}, {"kind", "triangle"}, {"period", 0.1},
                                                               {"amplitude", 2e-6}, {"periods", 2}, {"delay", 0.01}, {"dwell", 0.0}});
    (*references_)["feng_moving"] = samples("feng, still moving", moving_reference(kFengT, 2500, 1e-6));
    // Every kind, stored as fftuned stores them (server/json's new_controller), straight into the
    // daemon's database: no job makes an ilc_signal controller or an unstable model inverse.
    auto repo = storage::open_repository("sqlite:" + daemon_->database_path());
    const AxisModel dai_model = dai_double_mass(), feng_model = feng_piezo();
    for (const Case& k : cases()) {
      const storage::ControllerRecord rec = repo->create_controller(server::new_controller(
          k.controller, k.on_dai ? dai_model : feng_model, k.on_dai ? dai_ : feng_, k.label, Json::object(), std::nullopt, std::nullopt, "test"));
      (*ids_)[k.label] = static_cast<int>(rec.id);
      (*on_dai_)[k.label] = k.on_dai;
    }
    Eigen::VectorXcd poles(2), zeros(1);
    poles << 1.0, 0.5;
    zeros << 0.2;
    unstable_ = static_cast<int>(repo->create_controller(server::new_controller(
                                     FeedforwardController::model_inverse("zmetc", PreviewFilter(Zpk(zeros, poles, 2.0, TimeBase::discrete(kFengT)), 2)),
                                     feng_model, feng_, "unstable", Json::object(), std::nullopt, std::nullopt, "test"))
                                     .id);
  }
  static void TearDownTestSuite() {
    delete daemon_;
    daemon_ = nullptr;
    std::filesystem::remove_all(*dir_);
    delete dir_;
  }

  static std::string path(int id, const std::string& tail = "") { return "/api/v1/controllers/" + std::to_string(id) + tail; }
  Json get(const std::string& p) const {
    const auto r = daemon_->get(p);
    EXPECT_TRUE(r && r->status == 200) << p << ": " << (r ? r->body.substr(0, 500) : "no response");
    return body_json(r);
  }
  /// The reference's planned derivatives as the daemon gives them.
  Reference reference(int id) const {
    Json s = get("/api/v1/references/" + std::to_string(id) + "/signals");
    const std::vector<double> p = doubles(s["position"]);
    Eigen::MatrixXd m(static_cast<Eigen::Index>(p.size()), 5);
    const char* names[5] = {"position", "velocity", "acceleration", "jerk", "snap"};
    for (int k = 0; k < 5; ++k) {
      const std::vector<double> x = doubles(s[names[k]]);
      m.col(k) = Eigen::Map<const Eigen::VectorXd>(x.data(), static_cast<Eigen::Index>(x.size()));
    }
    const double T = get("/api/v1/references/" + std::to_string(id))["sample_time"];
    return {Signal(m.col(0), T), Signal(m.col(1), T), Signal(m.col(2), T), Signal(m.col(3), T), Signal(m.col(4), T)};
  }
  Eigen::VectorXd feedforward(int controller, int reference_id) const {
    const auto r = daemon_->post_json(path(controller, "/feedforward"), {{"reference_id", reference_id}});
    EXPECT_TRUE(r && r->status == 200) << (r ? r->body.substr(0, 500) : "no response");
    const std::vector<double> u = doubles(body_json(r)["u_ff"]);
    return Eigen::Map<const Eigen::VectorXd>(u.data(), static_cast<Eigen::Index>(u.size()));
  }
  /// The references a controller runs on: its axis's (an ILC signal only its own).
  std::vector<std::string> reference_names(const std::string& label) const {
    if (label == "ilc_signal") return {"feng_end"};
    return on_dai_->at(label) ? std::vector<std::string>{"dai_end", "dai_moving"} : std::vector<std::string>{"feng_end", "feng_moving"};
  }

  static Daemon* daemon_;
  static std::string* dir_;
  static int dai_, feng_, unstable_;
  static std::map<std::string, int>* ids_;
  static std::map<std::string, int>* references_;
  static std::map<std::string, bool>* on_dai_;
};

Daemon* ControllerExportApiTest::daemon_ = nullptr;
std::string* ControllerExportApiTest::dir_ = nullptr;
int ControllerExportApiTest::dai_ = 0, ControllerExportApiTest::feng_ = 0, ControllerExportApiTest::unstable_ = 0;
std::map<std::string, int>* ControllerExportApiTest::ids_ = new std::map<std::string, int>;
std::map<std::string, int>* ControllerExportApiTest::references_ = new std::map<std::string, int>;
std::map<std::string, bool>* ControllerExportApiTest::on_dai_ = new std::map<std::string, bool>;

TEST_F(ControllerExportApiTest, CFileReproducesPostFeedforwardForEveryKind) {
  for (const auto& [label, id] : *ids_) {
    SCOPED_TRACE(label);
    const auto r = daemon_->get(path(id, "/export?format=c"));
    ASSERT_TRUE(r && r->status == 200) << (r ? r->body.substr(0, 500) : "no response");
    EXPECT_EQ(r->get_header_value("Content-Type").rfind("text/x-csrc", 0), 0u) << r->get_header_value("Content-Type");
    EXPECT_NE(r->get_header_value("Content-Disposition").find("fftune_ff_" + std::to_string(id) + ".c"), std::string::npos);
    const CProgram program(r->body);
    ASSERT_TRUE(program.ok()) << program.error();
    const int P = preview_define(r->body);
    for (const std::string& name : reference_names(label)) {
      const int ref = references_->at(name);
      const Eigen::VectorXd endpoint = feedforward(id, ref);
      const Eigen::VectorXd c = c_feedforward(program, reference(ref), P, name.find("_end") != std::string::npos);
      const double agreement = relative_difference(c, endpoint);
      EXPECT_LE(agreement, 1e-9) << name;
      std::cout << "[ measured ] " << label << " on " << name << " (P = " << P << "): max |u_C − u_POST| / max |u_POST| = " << agreement << "\n";
    }
  }
}

TEST_F(ControllerExportApiTest, JsonIsTheDefinitionPlusTheStreamingForm) {
  const Json doc = get("/api/v1/openapi.json");
  const SchemaCheck check(doc);
  const Json& schema = doc["paths"]["/api/v1/controllers/{id}/export"]["get"]["responses"]["200"]["content"]["application/json"]["schema"];
  ASSERT_TRUE(schema.is_object());
  for (const auto& [label, id] : *ids_) {
    SCOPED_TRACE(label);
    Json j = get(path(id, "/export?format=json"));
    for (const std::string& problem : check.check(j, schema)) ADD_FAILURE() << "not as documented: " << problem;
    Json plain = get(path(id));
    EXPECT_EQ(j["definition"], plain["definition"]);
    EXPECT_EQ(j["id"], plain["id"]);
    EXPECT_EQ(j["kind"], plain["kind"]);
    Json& s = j["streaming"];
    ASSERT_TRUE(s.is_object());
    EXPECT_TRUE(s["stable"].get<bool>());
    const Json& def = plain["definition"];
    if (label == "ilc_signal") {
      EXPECT_EQ(s["preview"], 0);
      const Eigen::VectorXd u = feedforward(id, references_->at("feng_end"));
      EXPECT_EQ(doubles(s["table"]), std::vector<double>(u.data(), u.data() + u.size()));
      continue;
    }
    if (def.contains("deltaf")) {
      EXPECT_EQ(s["preview"], std::max(0, def["deltaf"]["d"].get<int>()));
      // ΔF's sections against its b, a evaluated directly (long double Horner), on a grid.
      const std::vector<double> b = doubles(def["deltaf"]["b"]), a = doubles(def["deltaf"]["a"]);
      const Json* path_json = nullptr;
      for (const Json& p : s["paths"])
        if (p["role"] == "deltaf") path_json = &p;
      ASSERT_NE(path_json, nullptr);
      EXPECT_EQ((*path_json)["input"], def["deltaf"]["input"]);
      const double T = def["sample_time"];
      for (double f = 0.1; f < 0.5 / T; f *= 1.3) {
        const std::complex<long double> w = std::polar(1.0L, -2.0L * static_cast<long double>(M_PI * f * T));
        std::complex<long double> B = 0, A = 0, h = (*path_json)["gain"].get<double>();
        for (std::size_t k = b.size(); k-- > 0;) B = B * w + static_cast<long double>(b[k]);
        for (std::size_t k = a.size(); k-- > 0;) A = A * w + static_cast<long double>(a[k]);
        for (int k = 0; k < (*path_json)["section_delay"].get<int>(); ++k) h *= w;
        for (const Json& q : (*path_json)["sections"]) {
          const std::vector<double> c = doubles(q);
          ASSERT_EQ(c.size(), 6u);
          h *= (static_cast<long double>(c[0]) + w * (static_cast<long double>(c[1]) + w * static_cast<long double>(c[2]))) /
               (static_cast<long double>(c[3]) + w * (static_cast<long double>(c[4]) + w * static_cast<long double>(c[5])));
        }
        ASSERT_LT(std::abs(h - B / A) / std::abs(B / A), 1e-10L) << f << " Hz";
      }
    } else if (def.contains("inverse")) {
      EXPECT_EQ(s["preview"], def["inverse"]["preview_steps"]);
    } else {
      EXPECT_EQ(s["preview"], 0);
    }
    if (def.contains("basis")) {
      // One gain path per term, with its coefficient and unit.
      std::size_t t = 0;
      for (const Json& p : s["paths"]) {
        if (p["role"] != "basis") continue;
        EXPECT_EQ(p["term"], def["basis"]["terms"][t]);
        EXPECT_EQ(p["gain"], def["basis"]["coefficients"][t]);
        EXPECT_EQ(p["gain_unit"], def["basis"]["units"][t]);
        ++t;
      }
      EXPECT_EQ(t, def["basis"]["terms"].size());
    }
  }
}

TEST_F(ControllerExportApiTest, MatFileLoadsInOctaveAndItsPathsReproduceFeedforward) {
  if (shell("command -v octave-cli > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "GNU Octave (octave-cli) is not installed: apt-get install octave (./fftune.sh test installs it: it is in fftune.sh PACKAGES)";
  const std::string dir = make_temp_dir();
  // For each controller and reference: u from the paths' num/den with filter(), and from the
  // sections with a transposed direct form II loop written here; both against POST's u_ff.
  const std::string script = R"(
function u = by_filter(d, preview)
  u = zeros(size(d, 1), 1);
  for p = 1:evalin('base', 'paths')
    num = evalin('base', sprintf('path%d_num', p)); den = evalin('base', sprintf('path%d_den', p));
    u = u + filter(num, den, d(:, evalin('base', sprintf('path%d_input', p)) + 1));
  end
end
function u = by_sections(d)
  u = zeros(size(d, 1), 1);
  for p = 1:evalin('base', 'paths')
    x = d(:, evalin('base', sprintf('path%d_input', p)) + 1);
    n = evalin('base', sprintf('path%d_delay', p));
    x = [zeros(n, 1); x(1:end - n)] * evalin('base', sprintf('path%d_gain', p));
    sos = evalin('base', sprintf('path%d_sos', p));
    for k = 1:size(sos, 1)
      y = zeros(size(x)); s1 = 0; s2 = 0;
      for i = 1:numel(x)
        y(i) = sos(k, 1) * x(i) + s1;
        s1 = sos(k, 2) * x(i) - sos(k, 5) * y(i) + s2;
        s2 = sos(k, 3) * x(i) - sos(k, 6) * y(i);
      end
      x = y;
    end
    if evalin('base', sprintf('exist(''path%d_fir'', ''var'')', p))
      x = filter(evalin('base', sprintf('path%d_fir', p)), 1, x);
    end
    u = u + x;
  end
end
)";
  write_file(dir + "/by_filter.m", script.substr(0, script.find("function u = by_sections")));
  write_file(dir + "/by_sections.m", script.substr(script.find("function u = by_sections")));
  std::ostringstream checks;
  int cases_run = 0;
  for (const auto& [label, id] : *ids_) {
    const auto r = daemon_->get(path(id, "/export?format=mat"));
    ASSERT_TRUE(r && r->status == 200) << label << ": " << (r ? r->body.substr(0, 300) : "no response");
    EXPECT_EQ(r->get_header_value("Content-Type"), "application/x-matlab-data");
    const std::string mat = dir + "/c" + std::to_string(id) + ".mat";
    write_file(mat, r->body);
    const Json def = get(path(id))["definition"];
    for (const std::string& name : reference_names(label)) {
      const int ref = references_->at(name);
      const Reference rf = reference(ref);
      const int P = label == "ilc_signal" ? 0 : get(path(id, "/export?format=json"))["streaming"]["preview"].get<int>();
      const Eigen::MatrixXd d = held_rows(rf, P);
      const Eigen::VectorXd u = feedforward(id, ref);
      std::ostringstream dtext, utext;
      dtext.precision(17);
      utext.precision(17);
      dtext << d;
      utext << u;
      const std::string stem = dir + "/" + std::to_string(id) + "_" + name;
      write_file(stem + "_d.txt", dtext.str());
      write_file(stem + "_u.txt", utext.str());
      checks << "clear; load('" << mat << "'); d = load('" << stem << "_d.txt'); u_post = load('" << stem << "_u.txt');\n";
      checks << "assert(abs(sample_time - " << std::setprecision(17) << def["sample_time"].get<double>() << ") == 0);\n";
      checks << "assert(strcmp(kind, '" << def["kind"].get<std::string>() << "'));\n";
      if (def.contains("deltaf")) {
        checks << "assert(isequal(deltaf_b, [" << def["deltaf"]["b"].dump() << "]));\n";
        checks << "assert(isequal(deltaf_a, [" << def["deltaf"]["a"].dump() << "]));\n";
        checks << "assert(deltaf_d == " << def["deltaf"]["d"] << ");\n";
      }
      if (def.contains("basis")) {
        checks << "assert(isequal(basis_coefficients, [" << def["basis"]["coefficients"].dump() << "]));\n";
        checks << "assert(strcmp(basis_terms, '" << def["basis"]["terms"][0].get<std::string>();
        for (std::size_t t = 1; t < def["basis"]["terms"].size(); ++t) checks << "," << def["basis"]["terms"][t].get<std::string>();
        checks << "'));\n";
      }
      if (label == "ilc_signal") {
        checks << "e1 = max(abs(u_ff(:) - u_post(:))) / max(abs(u_post)); e2 = e1;\n";
      } else {
        checks << "u1 = by_filter(d, preview); u2 = by_sections(d); assert(preview == " << P << ");\n";
        checks << "e1 = max(abs(u1(preview + 1:end) - u_post(:))) / max(abs(u_post));\n";
        checks << "e2 = max(abs(u2(preview + 1:end) - u_post(:))) / max(abs(u_post));\n";
      }
      checks << "printf('result %s|%s|%.3e|%.3e\\n', '" << label << "', '" << name << "', e1, e2);\n";
      ++cases_run;
    }
  }
  write_file(dir + "/checks.m", checks.str());
  const int rc = shell("cd " + dir + " && octave-cli -q --no-init-file checks.m > octave.log 2>&1");
  const std::string log = read_file(dir + "/octave.log");
  ASSERT_EQ(rc, 0) << log;
  std::istringstream lines(log);
  int results = 0;
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("result ", 0) != 0) continue;
    ++results;
    std::istringstream f(line.substr(7));
    std::string label, name, a, b;
    std::getline(f, label, '|');
    std::getline(f, name, '|');
    std::getline(f, a, '|');
    std::getline(f, b);
    const double by_filter = std::stod(a), by_sections = std::stod(b);
    std::cout << "[ measured ] octave " << label << " on " << name << ": filter(num, den) " << by_filter << ", sections " << by_sections
              << " (of max |u_ff|)\n";
    EXPECT_LE(by_sections, 1e-9) << line;
    EXPECT_LE(by_filter, 1e-6) << line;
  }
  EXPECT_EQ(results, cases_run) << log;
  std::filesystem::remove_all(dir);
}

TEST_F(ControllerExportApiTest, BadFormatsAndUnexportableControllersAreRefusedAndNothingIsWritten) {
  const int id = ids_->at("basis+deltaf d=7");
  const std::string before = sqlite_contents(daemon_->database_path());
  EXPECT_TRUE(is_problem(daemon_->get(path(id, "/export?format=matlab")), 400, "format"));
  EXPECT_TRUE(is_problem(daemon_->get(path(id, "/export?format=")), 400, "format"));
  EXPECT_TRUE(is_problem(daemon_->get(path(id, "/export")), 400, "format"));
  EXPECT_TRUE(is_problem(daemon_->get(path(id, "?format=mat")), 400, "format"));  // it used to answer JSON
  EXPECT_TRUE(is_problem(daemon_->get(path(987654, "/export?format=c")), 404));
  const auto refused = daemon_->get(path(unstable_, "/export?format=c"));
  EXPECT_TRUE(is_problem(refused, 422, "format"));
  if (refused) {
    EXPECT_NE(refused->body.find("outside the unit circle"), std::string::npos) << refused->body;
  }
  // Its definition and streaming form are still there to read, marked unstable.
  EXPECT_FALSE(get(path(unstable_, "/export?format=json"))["streaming"]["stable"].get<bool>());
  const auto mat = daemon_->get(path(unstable_, "/export?format=mat"));
  EXPECT_TRUE(mat && mat->status == 200);
  EXPECT_EQ(sqlite_contents(daemon_->database_path()), before);
}

}  // namespace
}  // namespace fftune::testing
