// The generated plant family of issue 18 at bench size: ≥ 1000 kept loops (rigid masses,
// double masses, mass–spring–dampers, piezo stages; delays, Padé, 50 µs … 2 ms; PID, lead–lag,
// notch, low-pass; Tustin and ZOH), each put through every check of
// tests/core/plant_family/plant_family.h: the three ILC algorithms (≥ 10× lower RMS error in 5
// iterations, or a structural refusal), the pipeline (never recommending a controller worse than
// the basis alone), the fitted acceleration (or static-gain) coefficient within 3 %, and IV
// tuning. Prints the success rate per check and every failure with its reason, as markdown for
// docs/reproductions.md, and appends one summary row (bench/summary_row.h).
//
// Run: build/release/bench/plant_family_bench [--loops N] [--first-seed S] [--deltaf D M N]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "bench/summary_row.h"
#include "tests/core/plant_family/plant_family.h"

using namespace fftune::testing;

int main(int argc, char** argv) {
  int loops = 1000;
  std::uint64_t first_seed = 1;
  CheckSpec spec;
  spec.pipeline_ilc_iterations = 8;  // seed 000's, the pipeline job's default
  spec.deltaf_d_max = 10;
  spec.deltaf_m_max = 10;
  spec.deltaf_n_max = 6;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--loops") && i + 1 < argc) loops = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--first-seed") && i + 1 < argc) first_seed = std::strtoull(argv[++i], nullptr, 10);
    else if (!std::strcmp(argv[i], "--deltaf") && i + 3 < argc) {
      spec.deltaf_d_max = std::atoi(argv[++i]);
      spec.deltaf_m_max = std::atoi(argv[++i]);
      spec.deltaf_n_max = std::atoi(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: %s [--loops N] [--first-seed S] [--deltaf D_MAX M_MAX N_MAX]\n", argv[0]);
      return 2;
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  int drawn = 0;
  std::map<std::string, int> rejections;
  std::vector<GeneratedLoop> kept;
  for (std::uint64_t seed = first_seed; static_cast<int>(kept.size()) < loops; ++seed, ++drawn) {
    GeneratedLoop loop = build_loop(draw_loop(seed));
    if (loop.kept) {
      kept.push_back(std::move(loop));
    } else {
      const std::string& r = loop.rejection;
      const std::string key = r.rfind("PM", 0) == 0 ? "PM < 25°" : r.rfind("GM", 0) == 0 ? "GM < 3 dB" : r.substr(0, r.find(" ("));
      ++rejections[key];
    }
  }
  const std::vector<std::string> order{"tc_inversion", "model_inversion", "noilc", "pipeline", "coefficient", "iv_tuning"};
  std::map<std::string, int> ok, refused, noted;
  std::map<std::string, std::map<std::string, int>> by_kind;  // check → plant kind → failures
  std::vector<std::pair<std::string, std::string>> failures;  // loop, what failed
  int all_ok = 0;
  for (const GeneratedLoop& loop : kept) {
    const LoopOutcome o = check_loop(loop, spec);
    all_ok += o.all_ok() ? 1 : 0;
    for (const CheckOutcome& c : o.checks) {
      if (c.ok) ++ok[c.name];
      if (c.refused) ++refused[c.name];
      if (!c.note.empty()) ++noted[c.name];
      if (!c.ok) {
        ++by_kind[c.name][to_string(loop.spec.plant)];
        failures.emplace_back(loop.description, c.name + ": " + c.reason);
      }
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double n = static_cast<double>(kept.size());
  std::printf("### Generated plant family: %zu kept loops of %d drawn (seeds %llu …), %.0f s\n\n", kept.size(), drawn,
              static_cast<unsigned long long>(first_seed), seconds);
  std::printf("Not kept (fftune's loop analysis):");
  for (const auto& [k, v] : rejections) std::printf(" %s %d;", k.c_str(), v);
  std::printf("\n\nΔF search d 0…%d, m 0…%d, n 0…%d; pipeline ILC %d iterations per stage.\n\n", spec.deltaf_d_max, spec.deltaf_m_max,
              spec.deltaf_n_max, spec.pipeline_ilc_iterations);
  std::printf("| check | succeeded | rate | refused (structural) | with a note |\n|---|---|---|---|---|\n");
  for (const std::string& c : order) {
    std::printf("| %s | %d / %zu | %.1f %% | %d | %d |\n", c.c_str(), ok[c], kept.size(), 100.0 * ok[c] / n, refused[c], noted[c]);
  }
  std::printf("| every check | %d / %zu | %.1f %% | | |\n\n", all_ok, kept.size(), 100.0 * all_ok / n);
  std::printf("A note: the learner changed its method and said why (tc_inversion: T_c⁻¹ u_fb through S G where NMPZITC would not converge).\n\n");
  std::printf("Failures by plant kind:");
  for (const auto& [check, kinds] : by_kind) {
    std::printf(" %s (", check.c_str());
    bool first = true;
    for (const auto& [kind, count] : kinds) {
      std::printf("%s%s %d", first ? "" : ", ", kind.c_str(), count);
      first = false;
    }
    std::printf(");");
  }
  std::printf("\n\nEvery failure:\n\n");
  for (const auto& [loop, what] : failures) std::printf("- %s — %s\n", loop.c_str(), what.c_str());
  // The target is a success rate, not a time: no comparison time.
  char agreement[160];
  std::snprintf(agreement, sizeof agreement, "%.1f %% of %zu loops pass every check (%s)", 100.0 * all_ok / n, kept.size(),
                all_ok >= 0.995 * n ? "met" : "NOT met");
  fftune::bench::summary_row("plant family (issue 18): loops tuned by every check", seconds, "success-rate target 99.5 %",
                             std::numeric_limits<double>::quiet_NaN(), agreement);
  return 0;
}
