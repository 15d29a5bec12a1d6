// fftune's filtering, stable inversion and norm-optimal ILC side by side with the GNU Octave
// peers a user would otherwise write (bench/peers/filter_tf.m, stable_inverse.m, noilc_lifted.m;
// /usr/bin/octave-cli, its signal package for residuez), in one run on the same data, which this
// driver writes out as float64 files. Prints one table: each figure with fftune's time, the
// comparison's, their ratio, and the largest difference of the results relative to fftune's
// largest sample.
//
// usage: kernels_peer [--repetitions R]   (default 7; the Octave rows say "not run" without
//        /usr/bin/octave-cli or the signal package)
// Times: fftune's the median of R calls (the lifted oracle: one call); Octave's measured inside
// its script with tic/toc around the computation (median of R, the lifted form one run) — its
// start-up, pkg load and the file reads are not counted.
#include "server/app/heap_settings.h"
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bench/kernels_data.h"
#include "bench/summary_row.h"
#include "bench/timing.h"
#include "core/ilc/noilc.h"
#include "core/inversion/stable_inversion.h"
#include "core/lti/conversions.h"
#include "core/lti/interconnect.h"
#include "core/presets/presets.h"
#include "core/signal/filter.h"
#include "core/stage/virtual_stage.h"

namespace {

using namespace fftune;
using fftune::bench::Clock;
using fftune::bench::median_seconds;
using fftune::bench::summary_row;
using fftune::bench::seconds_since;
namespace fs = std::filesystem;

constexpr const char* kOctave = "/usr/bin/octave-cli";


void write_doubles(const fs::path& path, const Eigen::Ref<const Eigen::VectorXd>& v) {
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(double)));
}

Eigen::VectorXd read_doubles(const fs::path& path) {
  std::ifstream f(path, std::ios::binary);
  std::vector<double> v;
  double x = 0;
  while (f.read(reinterpret_cast<char*>(&x), sizeof x)) v.push_back(x);
  return Eigen::Map<Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

// Octave's time per N (seconds; absent if the script did not run).
using PeerTimes = std::map<Eigen::Index, double>;

PeerTimes run_octave(const std::string& script, const std::string& args, const fs::path& dir) {
  PeerTimes times;
  const std::string path = std::string(FFTUNE_SOURCE_DIR) + "/bench/peers/" + script;
  if (!fs::exists(kOctave) || !fs::exists(path)) return times;
  const fs::path out = dir / (script + ".out");
  const std::string cmd = std::string(kOctave) + " --norc --quiet --no-history '" + path + "' " + args + " > '" + out.string() + "'";
  if (std::system(cmd.c_str()) != 0) return times;
  std::ifstream f(out);
  std::string line;
  while (std::getline(f, line)) {
    const nlohmann::json j = nlohmann::json::parse(line);
    times[j.at("N").get<Eigen::Index>()] = j.at("seconds").get<double>();
  }
  return times;
}

// max |a − b| / max |a| (a: fftune's result); NaN if the lengths differ.
double relative_difference(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  if (a.size() != b.size() || a.size() == 0) return NAN;
  return (a - b).cwiseAbs().maxCoeff() / a.cwiseAbs().maxCoeff();
}

std::string size_text(Eigen::Index n) {
  std::string s = std::to_string(n);
  for (int i = static_cast<int>(s.size()) - 3; i > 0; i -= 3) s.insert(static_cast<std::size_t>(i), " ");
  return s;
}

std::string ms(double seconds) {
  char b[32];
  std::snprintf(b, sizeof b, seconds < 0.01 ? "%.3f ms" : (seconds < 1 ? "%.1f ms" : "%.0f ms"), 1e3 * seconds);
  return b;
}

std::string difference_text(double relative) {
  char b[64];
  std::snprintf(b, sizeof b, "max abs difference / max abs fftune: %.1e", relative);
  return b;
}

/// One row of this driver's table; `summarize`: also a row of the run's one table (bench/summary.py).
void row(const std::string& figure, Eigen::Index N, double fftune_s, const PeerTimes& peer, const fs::path& result,
         const Eigen::VectorXd& fftune_result, bool summarize) {
  const auto it = peer.find(N);
  const std::string at_n = figure + ", N = " + size_text(N);
  if (it == peer.end()) {
    std::printf("| %s | %s | %s | not run | — | — |\n", figure.c_str(), size_text(N).c_str(), ms(fftune_s).c_str());
    if (summarize) summary_row(at_n, fftune_s, "GNU Octave", std::nan(""), "Octave not installed");
    return;
  }
  const double diff = relative_difference(fftune_result, read_doubles(result));
  std::printf("| %s | %s | %s | %s | %.1f× | %.1e |\n", figure.c_str(), size_text(N).c_str(), ms(fftune_s).c_str(), ms(it->second).c_str(),
              it->second / fftune_s, diff);
  if (summarize) summary_row(at_n, fftune_s, "GNU Octave", it->second, difference_text(diff));
}

}  // namespace

int main(int argc, char** argv) {
  int repetitions = 7;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::string(argv[i]) == "--repetitions") repetitions = std::max(1, std::atoi(argv[i + 1]));
  }
  // As fftuned (server/main.cc) and kernels_bench: buffers up to 64 MiB from the heap.
  fftune::server::keep_large_buffers_in_the_heap();
  const fs::path dir = fs::temp_directory_path() / ("fftune-kernels-peer-" + std::to_string(::getpid()));
  fs::create_directories(dir);

  // Filtering and stable inversion: the 10th-order plant of kernels_bench.
  const TransferFunction tf = to_transfer_function(bench::kernel_plant());
  const StableInverse inv = stable_inverse(to_state_space(bench::kernel_plant()));
  write_doubles(dir / "num.bin", tf.num());
  write_doubles(dir / "den.bin", tf.den());
  const std::vector<Eigen::Index> sizes = {1000, 10000, 100000, 1000000};
  std::string size_args;
  for (const Eigen::Index N : sizes) {
    write_doubles(dir / ("u_" + std::to_string(N) + ".bin"), bench::kernel_input(N).channel(0));
    size_args += " " + std::to_string(N);
  }
  const std::string dir_arg = "'" + dir.string() + "'";
  std::printf("| figure | N | fftune | Octave | ratio | max difference / max |fftune| |\n| --- | --- | --- | --- | --- | --- |\n");

  // One row per size: fftune's kernel on the input of N samples against the Octave script's run.
  const auto compare = [&](const char* script, const char* figure, const auto& kernel) {
    const PeerTimes peer = run_octave(script, dir_arg + " " + std::to_string(repetitions) + size_args, dir);
    for (const Eigen::Index N : sizes) {
      const Signal u = bench::kernel_input(N);
      Signal y = Signal::zeros(0, 1, bench::kKernelT);
      const double t = median_seconds(repetitions, [&] { y = kernel(u); });
      row(figure, N, t, peer, dir / ("y_" + std::to_string(N) + ".bin"), y.channel(0), N == sizes.back());
    }
  };
  compare("filter_tf.m", "`filter_causal` (transfer function) vs `filter(b, a, u)`", [&](const Signal& u) { return filter_causal(tf, u); });
  compare("stable_inverse.m", "`apply_stable_inverse` vs `residuez` + causal/anticausal `filter`",
          [&](const Signal& u) { return apply_stable_inverse(inv, u); });

  // Norm-optimal ILC: S G of dai-double-mass (9 states), as noilc_bench.
  const AxisModel axis = dai_double_mass();
  const StateSpace sg = loop_systems(axis.plant, axis.feedback).process_sensitivity;
  const NoilcWeights w{1e6, 1e-9, 1e-8};
  const int n = sg.states();
  const int r = sg.relative_degrees()(0);
  Eigen::VectorXd abcd(1 + n * n + 2 * n + 1 + 4);
  abcd(0) = n;
  abcd.segment(1, n * n) = Eigen::Map<const Eigen::VectorXd>(sg.A().data(), n * n);
  abcd.segment(1 + n * n, n) = sg.B().col(0);
  abcd.segment(1 + n * n + n, n) = sg.C().row(0).transpose();
  abcd(1 + n * n + 2 * n) = sg.D()(0, 0);
  abcd.tail(4) << w.we, w.wu, w.wdu, r;
  write_doubles(dir / "abcd.bin", abcd);
  const std::vector<Eigen::Index> noilc_sizes = {500, 1000, 2000};
  std::string noilc_args;
  for (const Eigen::Index N : noilc_sizes) {
    write_doubles(dir / ("u_" + std::to_string(N) + ".bin"), 100.0 * seeded_normal(N, 1, 1).col(0));
    write_doubles(dir / ("e_" + std::to_string(N) + ".bin"), 1e-6 * seeded_normal(N, 1, 2).col(0));
    noilc_args += " " + std::to_string(N);
  }
  const PeerTimes noilc_peer = run_octave("noilc_lifted.m", dir_arg + noilc_args, dir);
  for (const Eigen::Index N : noilc_sizes) {
    const Signal u(100.0 * seeded_normal(N, 1, 1), 2e-4), e(1e-6 * seeded_normal(N, 1, 2), 2e-4);
    Signal next = Signal::zeros(0, 1, 2e-4), lifted = Signal::zeros(0, 1, 2e-4);
    const double t = median_seconds(repetitions, [&] { next = noilc_update(sg, u, e, w); });
    const double t_lifted = median_seconds(1, [&] { lifted = noilc_update_lifted(sg, u, e, w); });
    const fs::path result = dir / ("y_" + std::to_string(N) + ".bin");
    const bool last = N == noilc_sizes.back();
    row("`noilc_update` (Riccati) vs Octave lifted form", N, t, noilc_peer, result, next.channel(0), last);
    row("`noilc_update_lifted` (fftune's oracle) vs Octave lifted form", N, t_lifted, noilc_peer, result, lifted.channel(0), false);
    if (last) {
      summary_row("`noilc_update` (Riccati), N = " + size_text(N), t, "lifted N×N oracle `noilc_update_lifted`", t_lifted,
                  difference_text(relative_difference(next.channel(0), lifted.channel(0))));
    }
  }
  std::printf("\nOctave: %s (its own time, tic/toc inside the script); the plant: 10th order, 2 anticausal modes; S G: %d states, "
              "relative degree %d\n",
              fs::exists(kOctave) ? "/usr/bin/octave-cli" : "not installed", n, r);
  fs::remove_all(dir);
  return 0;
}
