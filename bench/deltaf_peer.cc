// The ΔF search side by side, in one run on the same data (issue 8's harness for this kernel):
// fftune's search_deltaf on one core and on two, the independent-solve oracle kept in the code,
// and the numpy/scipy peer (bench/peers/deltaf_search.py, /usr/bin/python3). Prints one table:
// each figure with fftune's time, the comparison's, their ratio, and whether the selections agree.
//
// usage: deltaf_peer [--repetitions R] [--peer PATH]   (default R = 7; the peer skipped if absent)
// Times: fftune's the median of R runs; the oracle's and the peer's one run each (seconds long).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bench/deltaf_data.h"
#include "core/ff/deltaf.h"
#include "server/app/parallel_for.h"

namespace {

using namespace fftune;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

template <typename F>
double median_seconds(int repetitions, F&& f) {
  std::vector<double> t;
  for (int i = 0; i < repetitions; ++i) {
    const auto start = Clock::now();
    f();
    t.push_back(seconds_since(start));
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

std::string selection(const DeltaFCandidate& c) {
  char b[96];
  std::snprintf(b, sizeof b, "d %d, m %d, n %d (%.6g)", c.d, c.m, c.n, c.output_error_rms);
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  int repetitions = 7;
  std::string peer = std::string(FFTUNE_SOURCE_DIR) + "/bench/peers/deltaf_search.py";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--repetitions") repetitions = std::max(1, std::atoi(argv[i + 1]));
    else if (flag == "--peer") peer = argv[i + 1];
  }
  const bench::Data& data = bench::residual();
  const DeltaFSearchSpec spec;
  DeltaFSearchSpec two = spec;
  two.parallel_for = server::threads_parallel_for(2);

  DeltaFSearchResult fast, fast2, oracle;
  const double t_fast = median_seconds(repetitions, [&] { fast = search_deltaf(data.target, data.snap, DeltaFInput::kSnap, spec); });
  const double t_fast2 = median_seconds(repetitions, [&] { fast2 = search_deltaf(data.target, data.snap, DeltaFInput::kSnap, two); });
  const auto start = Clock::now();
  oracle = search_deltaf_independent(data.target, data.snap, DeltaFInput::kSnap, spec);
  const double t_oracle = seconds_since(start);

  // The peer reads the same data.
  double t_peer = NAN;
  std::string peer_selection = "(not run)";
  bool peer_same = false;
  if (std::filesystem::exists(peer) && std::filesystem::exists("/usr/bin/python3")) {
    const auto dir = std::filesystem::temp_directory_path() / ("fftune-deltaf-peer-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const auto csv = dir / "data.csv", out = dir / "peer.json";
    {
      std::ofstream f(csv);
      f.precision(17);
      for (Eigen::Index i = 0; i < data.target.length(); ++i) f << data.target.samples()(i, 0) << "," << data.snap.samples()(i, 0) << "\n";
    }
    const std::string cmd = "/usr/bin/python3 '" + peer + "' '" + csv.string() + "' > '" + out.string() + "'";
    if (std::system(cmd.c_str()) == 0) {
      std::ifstream f(out);
      const nlohmann::json j = nlohmann::json::parse(f);
      t_peer = j.at("seconds").get<double>();
      const auto& b = j.at("best");
      char s[96];
      std::snprintf(s, sizeof s, "d %d, m %d, n %d (%.6g)", b.at("d").get<int>(), b.at("m").get<int>(), b.at("n").get<int>(),
                    b.at("output_error").get<double>());
      peer_selection = s;
      peer_same = b.at("d") == fast.best.d && b.at("m") == fast.best.m && b.at("n") == fast.best.n &&
                  std::abs(b.at("output_error").get<double>() - fast.best.output_error_rms) <= 1e-6 * fast.best.output_error_rms;
    }
    std::filesystem::remove_all(dir);
  }

  const bool oracle_same = oracle.best.d == fast.best.d && oracle.best.m == fast.best.m && oracle.best.n == fast.best.n &&
                           std::abs(oracle.best.output_error_rms - fast.best.output_error_rms) <= 1e-9 * fast.best.output_error_rms;
  const bool two_same = fast2.best.d == fast.best.d && fast2.best.m == fast.best.m && fast2.best.n == fast.best.n &&
                        fast2.best.output_error_rms == fast.best.output_error_rms;
  std::printf("ΔF search, seed 000 residual on dai-double-mass: N = %lld, d 0…15, m 0…20, n 0…20 (%zu candidates, %d stable)\n",
              static_cast<long long>(data.target.length()), fast.candidates.size(), fast.stable_count);
  std::printf("fftune selects %s\n\n", selection(fast.best).c_str());
  std::printf("| figure | fftune | comparison | ratio | same selection |\n| --- | --- | --- | --- | --- |\n");
  std::printf("| search, 1 core, vs independent-solve oracle (1 core) | %.1f ms | %.0f ms | %.1f× | %s |\n", 1e3 * t_fast, 1e3 * t_oracle,
              t_oracle / t_fast, oracle_same ? "yes (1e-9)" : ("NO: " + selection(oracle.best)).c_str());
  if (std::isfinite(t_peer)) {
    std::printf("| search, 1 core, vs numpy/scipy peer | %.1f ms | %.0f ms | %.1f× | %s |\n", 1e3 * t_fast, 1e3 * t_peer, t_peer / t_fast,
                peer_same ? "yes (1e-6)" : ("NO: " + peer_selection).c_str());
  } else {
    std::printf("| search, 1 core, vs numpy/scipy peer | %.1f ms | not run (no %s or /usr/bin/python3 with numpy, scipy) | — | — |\n",
                1e3 * t_fast, peer.c_str());
  }
  std::printf("| search, 2 cores, vs 1 core | %.1f ms | %.1f ms | %.2f× | %s |\n", 1e3 * t_fast2, 1e3 * t_fast, t_fast / t_fast2,
              two_same ? "yes (bit for bit)" : "NO");
  return oracle_same && two_same && (!std::isfinite(t_peer) || peer_same) ? 0 : 1;
}
