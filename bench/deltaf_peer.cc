// The ΔF search side by side, in one run on the same data (issue 8's harness for this kernel):
// fftune's search_deltaf on one core and on two, the independent-solve oracle kept in the code,
// and the two peers a user would otherwise pick, fed the same data file: numpy/scipy
// (bench/peers/deltaf_search.py, /usr/bin/python3) and GNU Octave (bench/peers/deltaf_search.m,
// /usr/bin/octave-cli). Prints one table: each figure with fftune's time, the comparison's, their
// ratio, and whether the selections agree.
//
// usage: deltaf_peer [--repetitions R] [--peer PATH] [--octave-peer PATH]
//   (default R = 7; a peer is skipped, and said so, if its script or interpreter is absent)
// Times: fftune's the median of R runs, the oracle's the median of min(R, 3); each peer's one run
// (seconds long).
// A peer's time is its own, measured inside the script around the search (perf_counter, tic/toc):
// the interpreter's start-up and the CSV read are not in it.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bench/deltaf_data.h"
#include "bench/summary_row.h"
#include "bench/timing.h"
#include "core/ff/deltaf.h"
#include "server/app/heap_settings.h"
#include "server/app/parallel_for.h"

namespace {

using namespace fftune;
using fftune::bench::median_seconds;
using fftune::bench::summary_row;


std::string selection(const DeltaFCandidate& c) {
  char b[96];
  std::snprintf(b, sizeof b, "d %d, m %d, n %d (%.6g)", c.d, c.m, c.n, c.output_error_rms);
  return b;
}

constexpr const char* kPython = "/usr/bin/python3";
constexpr const char* kOctave = "/usr/bin/octave-cli";

// One peer's run: its own time for the search and its selection, compared with fftune's.
struct Peer {
  bool ran = false;
  double seconds = NAN;
  std::string selection = "(not run)";
  bool same = false;
};

// Runs `command` (which prints one JSON line: seconds, best {d, m, n, output_error}) into `out`.
Peer run_peer(bool available, const std::string& command, const std::filesystem::path& out, const DeltaFCandidate& fftune_best) {
  Peer p;
  if (!available) return p;
  const std::string cmd = command + " > '" + out.string() + "'";
  if (std::system(cmd.c_str()) != 0) return p;
  std::ifstream f(out);
  const nlohmann::json j = nlohmann::json::parse(f);
  p.ran = true;
  p.seconds = j.at("seconds").get<double>();
  const auto& b = j.at("best");
  const double error = b.at("output_error").get<double>();
  char s[96];
  std::snprintf(s, sizeof s, "d %d, m %d, n %d (%.6g)", b.at("d").get<int>(), b.at("m").get<int>(), b.at("n").get<int>(), error);
  p.selection = s;
  p.same = b.at("d") == fftune_best.d && b.at("m") == fftune_best.m && b.at("n") == fftune_best.n &&
           std::abs(error - fftune_best.output_error_rms) <= 1e-6 * fftune_best.output_error_rms;
  return p;
}

void print_peer_row(const std::string& figure, const std::string& name, const Peer& p, double t_fast, const std::string& missing) {
  summary_row(figure, t_fast, name, p.ran ? p.seconds : std::nan(""),
              !p.ran ? "no " + missing : p.same ? "same selection (1e-6)" : "OTHER selection: " + p.selection);
  if (p.ran) {
    std::printf("| search, 1 core, vs %s | %.1f ms | %.0f ms | %.1f× | %s |\n", name.c_str(), 1e3 * t_fast, 1e3 * p.seconds,
                p.seconds / t_fast, p.same ? "yes (1e-6)" : ("NO: " + p.selection).c_str());
  } else {
    std::printf("| search, 1 core, vs %s | %.1f ms | not run (no %s) | — | — |\n", name.c_str(), 1e3 * t_fast, missing.c_str());
  }
}

}  // namespace

int main(int argc, char** argv) {
  int repetitions = 7;
  std::string python_peer = std::string(FFTUNE_SOURCE_DIR) + "/bench/peers/deltaf_search.py";
  std::string octave_peer = std::string(FFTUNE_SOURCE_DIR) + "/bench/peers/deltaf_search.m";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--repetitions") repetitions = std::max(1, std::atoi(argv[i + 1]));
    else if (flag == "--peer") python_peer = argv[i + 1];
    else if (flag == "--octave-peer") octave_peer = argv[i + 1];
  }
  // As fftuned (server/app/heap_settings.h).
  server::keep_large_buffers_in_the_heap();
  const bench::Data& data = bench::residual();
  const DeltaFSearchSpec spec;
  DeltaFSearchSpec two = spec;
  two.parallel_for = server::threads_parallel_for(2);

  DeltaFSearchResult fast, fast2, oracle;
  const double t_fast = median_seconds(repetitions, [&] { fast = search_deltaf(data.target, data.snap, DeltaFInput::kSnap, spec); });
  const double t_fast2 = median_seconds(repetitions, [&] { fast2 = search_deltaf(data.target, data.snap, DeltaFInput::kSnap, two); });
  // The oracle as fftune: the median of several runs (3: it takes about a second each).
  const double t_oracle = median_seconds(std::min(repetitions, 3),
                                         [&] { oracle = search_deltaf_independent(data.target, data.snap, DeltaFInput::kSnap, spec); });

  // The peers read the same data file.
  const auto dir = std::filesystem::temp_directory_path() / ("fftune-deltaf-peer-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto csv = dir / "data.csv";
  {
    std::ofstream f(csv);
    f.precision(17);
    for (Eigen::Index i = 0; i < data.target.length(); ++i) f << data.target.samples()(i, 0) << "," << data.snap.samples()(i, 0) << "\n";
  }
  const Peer numpy = run_peer(std::filesystem::exists(kPython) && std::filesystem::exists(python_peer),
                              std::string(kPython) + " '" + python_peer + "' '" + csv.string() + "'", dir / "numpy.json", fast.best);
  const Peer octave = run_peer(std::filesystem::exists(kOctave) && std::filesystem::exists(octave_peer),
                               std::string(kOctave) + " --norc --quiet --no-history '" + octave_peer + "' '" + csv.string() + "'",
                               dir / "octave.json", fast.best);
  std::filesystem::remove_all(dir);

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
  const std::string figure = "ΔF search, N = " + std::to_string(data.target.length()) + ", " + std::to_string(fast.candidates.size()) +
                             " candidates, 1 core";
  summary_row(figure, t_fast, "independent-solve oracle (1 core)", t_oracle,
              oracle_same ? "same selection (1e-9)" : "OTHER selection: " + selection(oracle.best));
  print_peer_row(figure, "numpy/scipy peer", numpy, t_fast, python_peer + " or " + kPython + " with numpy, scipy");
  print_peer_row(figure, "GNU Octave peer", octave, t_fast, octave_peer + " or " + kOctave);
  std::printf("| search, 2 cores, vs 1 core | %.1f ms | %.1f ms | %.2f× | %s |\n", 1e3 * t_fast2, 1e3 * t_fast, t_fast / t_fast2,
              two_same ? "yes (bit for bit)" : "NO");
  summary_row("ΔF search, 2 cores", t_fast2, "the same search on 1 core", t_fast, two_same ? "same selection (bit for bit)" : "OTHER selection");
  summary_row(figure, t_fast, "target", 0.1, t_fast <= 0.1 ? "met" : "NOT met");
  return oracle_same && two_same && (!numpy.ran || numpy.same) && (!octave.ran || octave.same) ? 0 : 1;
}
