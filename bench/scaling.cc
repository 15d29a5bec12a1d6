// How each kernel's cost grows with N (issue 8, "Scaling"): median time and peak memory of one
// call at sizes across 10³ … 10⁶ samples (or the kernel's relevant range), the exponent fitted by
// least squares on log–log, and two plots drawn with fftune's own plotting module (web/plot):
// time vs N and memory vs N, both log–log.
//
// Kernels: filter_causal of the 10th-order plant of kernels_bench (transfer function and state
// space), apply_stable_inverse of that plant (causal + anticausal), norm-optimal ILC's exact
// update (noilc_update, Riccati; S G of dai-double-mass, 9 states), the Wigner–Ville distribution
// (N_W = 128), the ΔF search (default ranges, 7 056 candidates; the seed-000 residual tiled to
// N = 1 250 … 100 000) and the MDI-ILC update (mdi_update on feng-piezo, 4 taps).
//
// Method. Every (kernel, N) runs in a child forked from a parent that has done nothing large, so
// one measurement's heap cannot hide another's. The child builds its inputs, releases free heap
// (malloc_trim), resets its resident high-water mark to its current resident set (writing 5 to
// /proc/self/clear_refs, Linux ≥ 4.0: the set-up's temporaries no longer count), reads it
// (getrusage(RUSAGE_SELF).ru_maxrss), calls the kernel once, and reads it again: peak memory =
// the growth of the high-water mark over that one call (KiB resolution, pages actually touched;
// the output is included, the inputs are not). The child then times R more calls
// (R = 0.5 s / the first call's time, clamped to 3 … 15) and reports their median; the first,
// cold call is not timed. Allocator settings as fftuned's (mallopt: buffers up to 64 MiB from the
// heap, 128 MiB kept), one core.
//
// usage: scaling [--out DIR]   (DIR: where scaling_time.png and scaling_memory.png go; default
//        docs/img of the source tree). Prints the table for docs/performance.md.
#include "server/app/heap_settings.h"
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "bench/deltaf_data.h"
#include "bench/kernels_data.h"
#include "bench/summary_row.h"
#include "core/ff/deltaf.h"
#include "core/ff/mdi.h"
#include "core/ilc/noilc.h"
#include "core/ilc/wigner_ville.h"
#include "core/inversion/stable_inversion.h"
#include "core/lti/conversions.h"
#include "core/lti/interconnect.h"
#include "core/presets/presets.h"
#include "core/signal/filter.h"
#include "core/stage/virtual_stage.h"
#include "core/trajectory/triangle.h"
#include "web/plot/plot.h"

namespace {

using namespace fftune;
using Clock = std::chrono::steady_clock;

// One kernel: its sizes (the requested N; `prepare` may round to what the data allow) and a
// factory that builds the inputs for N and returns the call to measure with its actual N.
struct Prepared {
  Eigen::Index samples = 0;
  std::function<void()> call;
};

// Issue 8's target for a kernel: at N samples, at most `seconds` (and `mib` of peak memory).
struct Target {
  Eigen::Index samples = 0;  // 0: no target
  double seconds = NAN;
  double mib = NAN;  // NaN: no memory target
};

struct Kernel {
  std::string name;      // as in the table
  std::string label;     // legend text
  std::vector<Eigen::Index> sizes;
  std::function<Prepared(Eigen::Index)> prepare;
  Target target = {};
};

struct Point {
  Eigen::Index samples = 0;
  double seconds = NAN;
  double peak_kib = NAN;
  int repetitions = 0;
  bool high_water_reset = false;  // false: /proc/self/clear_refs refused, peak_kib a lower bound
};

// Sets the resident high-water mark to the current resident set; false if the kernel refuses.
bool reset_high_water() {
  std::FILE* f = std::fopen("/proc/self/clear_refs", "w");
  if (!f) return false;
  const bool written = std::fputs("5", f) >= 0;
  return std::fclose(f) == 0 && written;
}

long max_rss_kib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

// Sizes 10^(a/2) for a in [2 lo, 2 hi]: two per decade.
std::vector<Eigen::Index> half_decades(int lo, int hi) {
  std::vector<Eigen::Index> n;
  for (int a = 2 * lo; a <= 2 * hi; ++a) n.push_back(static_cast<Eigen::Index>(std::llround(std::pow(10.0, 0.5 * a))));
  return n;
}

std::vector<Kernel> kernels() {
  std::vector<Kernel> k;
  k.push_back({"filter_causal, transfer function (10th order)", "filter_causal TF", half_decades(3, 6), [](Eigen::Index N) {
                 auto tf = std::make_shared<TransferFunction>(to_transfer_function(bench::kernel_plant()));
                 auto u = std::make_shared<Signal>(bench::kernel_input(N));
                 return Prepared{N, [tf, u] { volatile double s = filter_causal(*tf, *u).samples()(0, 0); (void)s; }};
               }});
  k.push_back({"filter_causal, state space (10 states)", "filter_causal SS", half_decades(3, 6), [](Eigen::Index N) {
                 auto ss = std::make_shared<StateSpace>(to_state_space(bench::kernel_plant()));
                 auto u = std::make_shared<Signal>(bench::kernel_input(N));
                 return Prepared{N, [ss, u] { volatile double s = filter_causal(*ss, *u).samples()(0, 0); (void)s; }};
               }});
  k.push_back({"apply_stable_inverse (8 causal + 2 anticausal modes)", "apply_stable_inverse", half_decades(3, 6), [](Eigen::Index N) {
                 auto inv = std::make_shared<StableInverse>(stable_inverse(to_state_space(bench::kernel_plant())));
                 auto u = std::make_shared<Signal>(bench::kernel_input(N));
                 return Prepared{N, [inv, u] { volatile double s = apply_stable_inverse(*inv, *u).samples()(0, 0); (void)s; }};
               }});
  k.push_back({"noilc_update (exact, Riccati; 9 states)", "noilc_update", half_decades(3, 6), [](Eigen::Index N) {
                 const AxisModel axis = dai_double_mass();
                 auto sg = std::make_shared<StateSpace>(loop_systems(axis.plant, axis.feedback).process_sensitivity);
                 auto u = std::make_shared<Signal>(100.0 * seeded_normal(N, 1, 1), 2e-4);
                 auto e = std::make_shared<Signal>(1e-6 * seeded_normal(N, 1, 2), 2e-4);
                 return Prepared{N, [sg, u, e] {
                                   volatile double s = noilc_update(*sg, *u, *e, {1e6, 1e-9, 1e-8}).samples()(0, 0);
                                   (void)s;
                                 }};
               }});
  k.push_back({"wigner_ville (N_W = 128)", "wigner_ville", half_decades(3, 5), [](Eigen::Index N) {
                 auto e = std::make_shared<Signal>(bench::kernel_input(N));
                 return Prepared{N, [e] { volatile double s = wigner_ville(*e, 128).values(0, 0); (void)s; }};
               }});
  // The ΔF data come in whole moves of 1 250 samples.
  k.push_back({"search_deltaf (7 056 candidates)", "search_deltaf", {1250, 3750, 12500, 37500, 100000}, [](Eigen::Index N) {
                 auto data = std::make_shared<bench::Data>(bench::tiled(std::max<Eigen::Index>(1, N / 1250)));
                 return Prepared{data->target.length(), [data] {
                                   volatile double s =
                                       search_deltaf(data->target, data->snap, DeltaFInput::kSnap, DeltaFSearchSpec{}).best.output_error_rms;
                                   (void)s;
                                 }};
               }});
  // feng-piezo triangles: 1 000 samples per period plus 401 of delay and dwell.
  k.push_back({"mdi_update (feng-piezo, 4 taps)", "mdi_update", {1000, 3000, 10000, 30000, 100000, 300000, 1000000}, [](Eigen::Index N) {
                 const AxisModel axis = feng_piezo();
                 const int periods = static_cast<int>(std::max<Eigen::Index>(1, N / 1000));
                 const Reference r = triangle_reference({0.1, 2e-6, periods, 0.01, 0.03}, axis.sample_time_s);
                 auto c = std::make_shared<MdiController>(MdiController{mdi_model_part(axis.plant), Eigen::VectorXd::Zero(4)});
                 VirtualStage stage(axis.simulator);
                 auto t = std::make_shared<TrialSignals>(stage.run({r.position, c->feedforward(r.position), std::nullopt}));
                 auto fb = std::make_shared<StateSpace>(axis.feedback);
                 return Prepared{r.length(), [c, t, fb] {
                                   volatile double s = mdi_update(*fb, *c, t->r, t->y, t->e, MdiSettings{}).theta_next(0);
                                   (void)s;
                                 }};
               }});
  // Issue 8's targets.
  const auto set_target = [&k](const std::string& label, Target t) {
    for (Kernel& kernel : k) {
      if (kernel.label == label) kernel.target = t;
    }
  };
  set_target("filter_causal TF", {1000000, 0.05});
  set_target("filter_causal SS", {1000000, 0.05});
  set_target("apply_stable_inverse", {1000000, 0.05});
  set_target("noilc_update", {100000, 0.1, 64.0});
  set_target("wigner_ville", {10000, 0.2});
  return k;
}

// Runs one (kernel, N) in a child; see the file comment.
Point measure(const Kernel& kernel, Eigen::Index N) {
  int fd[2];
  if (pipe(fd) != 0) return {};
  const pid_t pid = fork();
  if (pid == 0) {
    close(fd[0]);
    Point p;
    Prepared prepared = kernel.prepare(N);
    p.samples = prepared.samples;
    malloc_trim(0);
    p.high_water_reset = reset_high_water();
    const long before = max_rss_kib();
    auto start = Clock::now();
    prepared.call();
    const double first = std::chrono::duration<double>(Clock::now() - start).count();
    p.peak_kib = static_cast<double>(max_rss_kib() - before);
    p.repetitions = std::clamp(static_cast<int>(0.5 / std::max(first, 1e-6)), 3, 15);
    std::vector<double> t;
    for (int i = 0; i < p.repetitions; ++i) {
      start = Clock::now();
      prepared.call();
      t.push_back(std::chrono::duration<double>(Clock::now() - start).count());
    }
    std::sort(t.begin(), t.end());
    p.seconds = t[t.size() / 2];
    const ssize_t written = write(fd[1], &p, sizeof p);
    _exit(written == static_cast<ssize_t>(sizeof p) ? 0 : 1);
  }
  close(fd[1]);
  Point p;
  const ssize_t got = read(fd[0], &p, sizeof p);
  close(fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (got != static_cast<ssize_t>(sizeof p) || !WIFEXITED(status) || WEXITSTATUS(status) != 0) return {};
  return p;
}

// Least-squares slope of log10 y on log10 x over the points with y > floor and N ≥ from.
double fitted_exponent(const std::vector<Point>& points, bool memory, double floor, double from = 0.0) {
  std::vector<double> x, y;
  for (const Point& p : points) {
    if (static_cast<double>(p.samples) < from) continue;
    const double v = memory ? p.peak_kib : p.seconds;
    if (v > floor) {
      x.push_back(std::log10(static_cast<double>(p.samples)));
      y.push_back(std::log10(v));
    }
  }
  if (x.size() < 2) return NAN;
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) mx += x[i], my += y[i];
  mx /= static_cast<double>(x.size());
  my /= static_cast<double>(x.size());
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < x.size(); ++i) sxy += (x[i] - mx) * (y[i] - my), sxx += (x[i] - mx) * (x[i] - mx);
  return sxy / sxx;
}

// Below 1 MiB the growth of the high-water mark is mostly page granularity and the heap's slack.
constexpr double kMemoryFitFloorKib = 1024.0;

std::string exponent_text(double e) {
  if (!std::isfinite(e)) return "—";
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", e);
  return b;
}

plot::Figure scaling_figure(const std::vector<Kernel>& ks, const std::vector<std::vector<Point>>& results, bool memory,
                            const std::string& subtitle) {
  plot::Panel panel;
  panel.x_label = "trial length N (samples)";
  panel.y_label = memory ? "peak resident growth of one call (MiB)" : "median time of one call (ms)";
  panel.x_scale = plot::Scale::log10;
  panel.y_scale = plot::Scale::log10;
  for (std::size_t i = 0; i < ks.size(); ++i) {
    const auto& pts = results[i];
    plot::Series s;
    const double e = fitted_exponent(pts, memory, memory ? kMemoryFitFloorKib : 0.0);
    s.label = ks[i].label + " (N^" + exponent_text(e) + ")";
    s.x.resize(static_cast<Eigen::Index>(pts.size()));
    s.y.resize(static_cast<Eigen::Index>(pts.size()));
    for (std::size_t j = 0; j < pts.size(); ++j) {
      s.x(static_cast<Eigen::Index>(j)) = static_cast<double>(pts[j].samples);
      // Memory growth of 0 KiB (the call fit in pages already resident) is not drawable on a log axis: a gap.
      s.y(static_cast<Eigen::Index>(j)) = memory ? (pts[j].peak_kib > 0 ? pts[j].peak_kib / 1024.0 : std::numeric_limits<double>::quiet_NaN()) : 1e3 * pts[j].seconds;
    }
    s.color = plot::palette_color(i);
    s.markers = true;
    // The two filters' memory curves coincide (both allocate just the output): dashes keep both visible.
    if (i == 1) s.style = plot::LineStyle::dashed;
    panel.series.push_back(std::move(s));
  }
  panel.legend = plot::LegendPlacement::lower_right;  // the curves rise to the upper right
  plot::Figure fig;
  fig.width_px = 1000;
  fig.height_px = 650;
  fig.title = (memory ? "Peak memory per call vs N, " : "Time per call vs N, ") + subtitle;
  fig.panels = {panel};
  return fig;
}

void write_png(const std::filesystem::path& path, const plot::Figure& fig) {
  const std::vector<unsigned char> png = plot::render_png(fig);
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
}

std::string size_text(Eigen::Index n) {
  std::string s = std::to_string(n);
  for (int i = static_cast<int>(s.size()) - 3; i > 0; i -= 3) s.insert(static_cast<std::size_t>(i), " ");
  return s;
}

}  // namespace

// The kernel's target as a row of the run's one table (bench/summary.py), with the fitted time
// exponent: issue 8 asks for these kernels to be linear in N.
void summarize_target(const Kernel& k, const std::vector<Point>& pts) {
  if (k.target.samples == 0) return;
  const auto at = std::find_if(pts.begin(), pts.end(), [&](const Point& p) { return p.samples == k.target.samples; });
  if (at == pts.end()) return;
  const double mib = at->peak_kib / 1024.0;
  const bool met = at->seconds <= k.target.seconds && !(mib > k.target.mib);
  std::string agreement = std::string(met ? "met" : "NOT met") + "; time ∝ N^" + exponent_text(fitted_exponent(pts, false, 0.0));
  if (!std::isnan(k.target.mib)) {
    char b[96];
    std::snprintf(b, sizeof b, "; peak memory %.1f MiB (target ≤ %.0f MiB)", mib, k.target.mib);
    agreement += b;
  }
  bench::summary_row(k.name + ", N = " + size_text(at->samples), at->seconds, "target", k.target.seconds, agreement);
}

int main(int argc, char** argv) {
  std::filesystem::path out = std::filesystem::path(FFTUNE_SOURCE_DIR) / "docs" / "img";
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::string(argv[i]) == "--out") out = argv[i + 1];
  }
  fftune::server::keep_large_buffers_in_the_heap();
  double load[3] = {NAN, NAN, NAN};
  getloadavg(load, 3);
  const std::time_t now = std::time(nullptr);
  char when[64];
  std::strftime(when, sizeof when, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));

  const std::vector<Kernel> ks = kernels();
  std::vector<std::vector<Point>> results(ks.size());
  const auto start = Clock::now();
  for (std::size_t i = 0; i < ks.size(); ++i) {
    for (const Eigen::Index N : ks[i].sizes) {
      const Point p = measure(ks[i], N);
      if (p.repetitions == 0) {
        std::fprintf(stderr, "scaling: %s at N = %lld failed\n", ks[i].name.c_str(), static_cast<long long>(N));
        return 1;
      }
      std::fprintf(stderr, "%-55s N = %8lld  %10.3f ms  %+9.1f MiB  (median of %d)\n", ks[i].name.c_str(), static_cast<long long>(p.samples),
                   1e3 * p.seconds, p.peak_kib / 1024.0, p.repetitions);
      results[i].push_back(p);
    }
  }
  for (std::size_t i = 0; i < ks.size(); ++i) summarize_target(ks[i], results[i]);
  double end_load[3] = {NAN, NAN, NAN};
  getloadavg(end_load, 3);
  const double total_s = std::chrono::duration<double>(Clock::now() - start).count();

  std::printf("Scaling, %s, %.0f s; load average %.2f at the start, %.2f at the end (1 min)\n\n", when, total_s, load[0], end_load[0]);
  bool all_reset = true;
  for (const auto& pts : results)
    for (const Point& p : pts) all_reset = all_reset && p.high_water_reset;
  if (!all_reset) std::printf("(/proc/self/clear_refs refused somewhere: those peaks are lower bounds)\n\n");
  std::printf("| kernel | N | time at the largest N | time exponent, all sizes | time exponent, last decade | peak memory at the largest N | "
              "memory exponent (sizes ≥ 1 MiB) |\n");
  std::printf("| --- | --- | --- | --- | --- | --- | --- |\n");
  for (std::size_t i = 0; i < ks.size(); ++i) {
    const auto& pts = results[i];
    const Point& last = pts.back();
    const double decade = 0.099 * static_cast<double>(last.samples);
    std::printf("| %s | %s … %s (%zu sizes) | %.3g ms | %s | %s | %.1f MiB | %s |\n", ks[i].name.c_str(), size_text(pts.front().samples).c_str(),
                size_text(last.samples).c_str(), pts.size(), 1e3 * last.seconds, exponent_text(fitted_exponent(pts, false, 0.0)).c_str(),
                exponent_text(fitted_exponent(pts, false, 0.0, decade)).c_str(), last.peak_kib / 1024.0,
                exponent_text(fitted_exponent(pts, true, kMemoryFitFloorKib)).c_str());
  }
  std::printf("\nEvery point (N, median time, peak memory, repetitions):\n\n| kernel | N | time (ms) | peak memory (MiB) | R |\n");
  std::printf("| --- | --- | --- | --- | --- |\n");
  for (std::size_t i = 0; i < ks.size(); ++i) {
    for (const Point& p : results[i]) {
      std::printf("| %s | %s | %.4g | %.2f | %d |\n", ks[i].label.c_str(), size_text(p.samples).c_str(), 1e3 * p.seconds, p.peak_kib / 1024.0,
                  p.repetitions);
    }
  }

  std::filesystem::create_directories(out);
  char subtitle[160];
  std::snprintf(subtitle, sizeof subtitle, "one core, %s, load %.1f (legend: fitted N^k)", when, load[0]);
  write_png(out / "scaling_time.png", scaling_figure(ks, results, false, subtitle));
  write_png(out / "scaling_memory.png", scaling_figure(ks, results, true, subtitle));
  std::printf("\nwrote %s and %s\n", (out / "scaling_time.png").c_str(), (out / "scaling_memory.png").c_str());
  return 0;
}
