#include "core/ff/deltaf.h"

#include <Eigen/QR>
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <vector>

#include "core/common/checks.h"
#include "core/lti/polynomial.h"
#include "core/lti/transfer_function.h"
#include "core/signal/filter.h"

namespace fftune {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// A scaled (unit-norm) column closer than this to the span of the columns before it makes the
// model over-parameterized.
constexpr double kRankTolerance = 1e-10;
constexpr int kMaxOrder = 60;

// Rows per block of the TSQR: at least K (so that one block spans R), at least 1024 (so that
// the stacked R is a small part of each QR: ≤ (1 + K/1024) × the flops of one QR of all rows).
Eigen::Index row_block(Eigen::Index columns) { return std::max<Eigen::Index>(columns, 1024); }

struct Data {
  Eigen::VectorXd t, x;
  double sample_time_s;
};

Data prepare(const Signal& target, const Signal& input) {
  FFTUNE_CHECK_ARG(target.channels() == 1, "target", "the ΔF search is SISO: give one channel, got " + std::to_string(target.channels()));
  FFTUNE_CHECK_ARG(input.channels() == 1, "input", "the ΔF search is SISO: give one channel, got " + std::to_string(input.channels()));
  FFTUNE_CHECK_ARG(target.length() == input.length(), "input",
                   "length " + std::to_string(input.length()) + " differs from the target's " + std::to_string(target.length()));
  require_sample_time(input, target.sample_time_s(), "input");
  // Checked before the maxima below, which are undefined on an empty vector.
  FFTUNE_CHECK_ARG(target.length() > 0, "target", "the target (ILC signal) has no samples");
  Data d{target.channel(0), input.channel(0), target.sample_time_s()};
  FFTUNE_CHECK_ARG(d.t.cwiseAbs().maxCoeff() > 0.0, "target", "the target (ILC signal) is identically zero: nothing to fit");
  FFTUNE_CHECK_ARG(d.x.cwiseAbs().maxCoeff() > 0.0, "input", "the input is identically zero: nothing can be fitted");
  return d;
}

// t(i − k), zero for i − k < 0.
Eigen::VectorXd target_lag(const Eigen::VectorXd& t, int k) {
  const Eigen::Index N = t.size();
  Eigen::VectorXd c = Eigen::VectorXd::Zero(N);
  if (k < N) c.tail(N - k) = t.head(N - k);
  return c;
}

// x(i + s), zero outside [0, N).
Eigen::VectorXd input_shift(const Eigen::VectorXd& x, int s) {
  const Eigen::Index N = x.size();
  Eigen::VectorXd c = Eigen::VectorXd::Zero(N);
  if (s >= 0) {
    if (s < N) c.head(N - s) = x.tail(N - s);
  } else if (-s < N) {
    c.tail(N + s) = x.head(N + s);
  }
  return c;
}

double rms(const Eigen::VectorXd& v) { return std::sqrt(v.squaredNorm() / static_cast<double>(v.size())); }

// From the regression coefficients θ = (−a_1 … −a_n, b_0 … b_m).
DeltaFModel model_from(const Eigen::Ref<const Eigen::VectorXd>& theta, int d, int m, int n, DeltaFInput kind, double T) {
  DeltaFModel model;
  model.d = d;
  model.input = kind;
  model.sample_time_s = T;
  model.a.resize(n + 1);
  model.a(0) = 1.0;
  for (int k = 1; k <= n; ++k) model.a(k) = -theta(k - 1);
  model.b = theta.segment(n, m + 1);
  return model;
}

// Poles p with |p| ≥ 1 → 1/p̄ (0.999·p/|p| on the circle), then any beyond the radius
// 1 − margin onto it; A rescaled to keep A(1).
DeltaFModel reflect_unstable_poles(const DeltaFModel& model, double margin) {
  DeltaFModel out = model;
  out.stabilized = true;
  Eigen::VectorXcd roots = poly_roots(model.a);
  const double rho = 1.0 - margin;
  for (Eigen::Index i = 0; i < roots.size(); ++i) {
    const double r = std::abs(roots(i));
    if (r > 1.0 + 1e-12) roots(i) = 1.0 / std::conj(roots(i));
    else if (r >= 1.0 - 1e-12) roots(i) *= 0.999 / r;
    if (margin > 0.0 && std::abs(roots(i)) > rho) roots(i) *= rho / std::abs(roots(i));
  }
  Eigen::VectorXd a = poly_from_roots(roots);
  const double old_dc = model.a.sum();
  const double new_dc = a.sum();
  // Keep the static gain of 1/A; A is kept monic when A(1) = 0 (a pole at z = 1 moved inside).
  if (std::abs(old_dc) > 1e-12 && std::abs(new_dc) > 1e-12) out.b *= new_dc / old_dc;
  out.a = a;
  return out;
}

// Every root of z^n + a_1 z^{n−1} + … within the radius 1 − margin: the roots of A(ρz)/ρ^n are
// those of A divided by ρ, so Schur–Cohn on a_k / ρ^k.
bool stable_within(const Eigen::Ref<const Eigen::VectorXd>& a, double margin) {
  if (margin <= 0.0) return schur_cohn_stable(a);
  std::array<double, kMaxOrder + 1> scaled;
  const double rho = 1.0 - margin;
  double f = 1.0;
  for (Eigen::Index k = 0; k < a.size(); ++k, f /= rho) scaled[static_cast<std::size_t>(k)] = a(k) * f;
  return schur_cohn_stable(Eigen::Map<const Eigen::VectorXd>(scaled.data(), a.size()));
}

// RMS of t − ŷ with ŷ(i) = w(i + d) (zero outside [0, N)) and w = (1/A)(B x) from zero state:
// the FIR part as m + 1 vectorized axpys, then the recursion of A of order n only. The same
// filter as DeltaFModel::apply (which runs B/A padded to max(m, n) in one transposed direct form,
// on Signals) in another order of operations — equal to rounding (DeltaFTest checks 1e-10) — and
// the hot loop of the search: no Signal, no allocation beyond the thread's two work vectors.
double output_error_rms(const DeltaFModel& model, const Data& data) {
  const Eigen::Index N = data.t.size();
  thread_local Eigen::VectorXd w;
  w.setZero(N);
  for (Eigen::Index k = 0; k < model.b.size() && k < N; ++k) w.tail(N - k) += model.b(k) * data.x.head(N - k);
  // 1/A in transposed direct form II: per sample one add and one multiply-add on the critical
  // path; the n state updates are independent of each other (and vectorize).
  const Eigen::Index n = model.a.size() - 1;
  if (n > 0) {
    const double* a = model.a.data();
    double* y = w.data();
    double state[kMaxOrder + 1] = {};
    for (Eigen::Index j = 0; j < N; ++j) {
      const double yj = y[j] + state[0];
      for (Eigen::Index i = 0; i + 1 < n; ++i) state[i] = state[i + 1] - a[i + 1] * yj;
      state[n - 1] = -a[n] * yj;
      y[j] = yj;
    }
  }
  // Σ (t(i) − w(i + d))² over i, with w zero outside [0, N).
  const Eigen::Index d = model.d;
  const Eigen::Index lo = std::max<Eigen::Index>(0, -d), hi = std::min<Eigen::Index>(N, N - d);  // i with 0 ≤ i + d < N
  double sum = 0.0;
  if (hi > lo) sum = (data.t.segment(lo, hi - lo) - w.segment(lo + d, hi - lo)).squaredNorm();
  if (lo > 0) sum += data.t.head(std::min(lo, N)).squaredNorm();
  if (hi < N) sum += data.t.tail(N - std::max<Eigen::Index>(hi, 0)).squaredNorm();
  return std::sqrt(sum / static_cast<double>(N));
}

// output_error_rms for up to kLanes models at once (the candidates of one (d, n), so one order
// of A): the lanes' recursions are independent chains, interleaved sample by sample, which hides
// the latency of each chain's add and multiply-add — the search's hot loop. Per lane the same
// operations as output_error_rms, so the results agree to rounding.
constexpr int kLanes = 4;
void output_error_rms_batch(const DeltaFModel* const* models, int count, const Data& data, double* out) {
  const Eigen::Index N = data.t.size();
  Eigen::Index n = 0;
  for (int l = 0; l < count; ++l) n = std::max<Eigen::Index>(n, models[l]->a.size() - 1);
  thread_local Eigen::MatrixXd w;  // N × kLanes: lane l's FIR output, then its ŷ, in column l
  w.setZero(N, kLanes);
  for (int l = 0; l < count; ++l) {
    const DeltaFModel& m = *models[l];
    for (Eigen::Index k = 0; k < m.b.size() && k < N; ++k) w.col(l).tail(N - k) += m.b(k) * data.x.head(N - k);
  }
  // Four lanes as one GCC/Clang vector value (SSE2 pairs on x86-64, NEON on ARM): the state
  // update of all lanes is one vector multiply-subtract per order.
  typedef double Lanes __attribute__((vector_size(kLanes * sizeof(double))));
  Lanes a[kMaxOrder + 1] = {};
  for (int l = 0; l < count; ++l)
    for (Eigen::Index k = 1; k < models[l]->a.size(); ++k) a[k][l] = models[l]->a(k);
  if (n > 0) {
    Lanes state[kMaxOrder + 1] = {};
    double* y = w.data();  // sample j of lane l at y[l·N + j]
    for (Eigen::Index j = 0; j < N; ++j) {
      const Lanes in = {y[j], y[N + j], y[2 * N + j], y[3 * N + j]};
      const Lanes yj = in + state[0];
      for (Eigen::Index i = 0; i + 1 < n; ++i) state[i] = state[i + 1] - a[i + 1] * yj;
      state[n - 1] = -a[n] * yj;
      for (int l = 0; l < kLanes; ++l) y[l * N + j] = yj[l];
    }
  }
  for (int l = 0; l < count; ++l) {
    const Eigen::Index d = models[l]->d;
    const Eigen::Index lo = std::max<Eigen::Index>(0, -d), hi = std::min<Eigen::Index>(N, N - d);
    double sum = 0.0;
    if (hi > lo) sum = (data.t.segment(lo, hi - lo) - w.col(l).segment(lo + d, hi - lo)).squaredNorm();
    if (lo > 0) sum += data.t.head(std::min(lo, N)).squaredNorm();
    if (hi < N) sum += data.t.tail(N - std::max<Eigen::Index>(hi, 0)).squaredNorm();
    out[l] = std::sqrt(sum / static_cast<double>(N));
  }
}

// Sets c's stability flags from its fitted A (1 for a rank-deficient fit) and whether it is
// scored: stable, or unstable and stabilized by the policy.
bool classify(DeltaFCandidate& c, const Eigen::Ref<const Eigen::VectorXd>& a, UnstableCandidates policy, double margin) {
  c.stable = stable_within(a, margin);
  c.stabilized = false;
  c.output_error_rms = kNaN;
  if (c.rank_deficient) return false;
  if (c.stable) return true;
  if (policy == UnstableCandidates::kExclude) return false;
  c.stabilized = true;
  return true;
}

// Stability and stabilization of one fitted candidate: the model whose output error ranks it, or
// nullopt if it is not ranked (rank deficient, or unstable and excluded).
std::optional<DeltaFModel> model_to_score(DeltaFCandidate& c, const DeltaFModel& fitted, UnstableCandidates policy, double margin) {
  if (!classify(c, fitted.a, policy, margin)) return std::nullopt;
  return c.stabilized ? reflect_unstable_poles(fitted, margin) : fitted;
}

// Stability, stabilization and output error of one fitted candidate.
void score(DeltaFCandidate& c, const DeltaFModel& fitted, const Data& data, UnstableCandidates policy, double margin) {
  const std::optional<DeltaFModel> model = model_to_score(c, fitted, policy, margin);
  if (!model) return;
  c.output_error_rms = output_error_rms(*model, data);
  if (!std::isfinite(c.output_error_rms)) c.output_error_rms = kNaN;
}

// Ranking: smaller output error; ties to fewer parameters, then smaller d. Two errors tie when
// they differ by less than 1e-12 of the larger or of the target's RMS: errors at the rounding
// level (an exactly representable target) carry no information, and ranking them would pick an
// over-parameterized equivalent of the exact model.
bool better(const DeltaFCandidate& a, const DeltaFCandidate& b, double target_rms) {
  if (!b.ranked()) return a.ranked();
  if (!a.ranked()) return false;
  const double tol = 1e-12 * std::max({a.output_error_rms, b.output_error_rms, target_rms});
  if (std::abs(a.output_error_rms - b.output_error_rms) > tol) return a.output_error_rms < b.output_error_rms;
  if (a.m + a.n != b.m + b.n) return a.m + a.n < b.m + b.n;
  return a.d < b.d;
}

// Per-d summaries, counts and the rule; best_model is refitted for the winner.
void summarize(DeltaFSearchResult& r, const DeltaFSearchSpec& spec, const Data& data, DeltaFInput kind,
               const std::function<DeltaFModel(int, int, int)>& refit) {
  r.target_rms = rms(data.t);
  for (int d = spec.d_min; d <= spec.d_max; ++d) {
    const DeltaFCandidate* best_out = nullptr;
    const DeltaFCandidate* best_eq = nullptr;
    for (const DeltaFCandidate& c : r.candidates) {
      if (c.d != d || c.rank_deficient) continue;
      if (c.ranked() && (!best_out || better(c, *best_out, r.target_rms))) best_out = &c;
      if (!best_eq || c.equation_error_rms < best_eq->equation_error_rms) best_eq = &c;
    }
    if (best_out) {
      r.best_per_d.push_back(*best_out);
    } else {
      DeltaFCandidate none;
      none.d = d;
      none.equation_error_rms = kNaN;
      none.output_error_rms = kNaN;
      r.best_per_d.push_back(none);
    }
    if (best_eq) r.best_equation_error_per_d.push_back(*best_eq);
  }
  for (const DeltaFCandidate& c : r.candidates) {
    if (c.rank_deficient) ++r.rank_deficient_count;
    else if (c.stable) ++r.stable_count;
    else ++r.unstable_count;
    if (c.ranked() && (!r.found || better(c, r.best, r.target_rms))) {
      r.best = c;
      r.found = true;
    }
  }
  r.selection_rule = std::string("smallest RMS output error (the filter run on the input from zero state, against the target) among ") +
                     (spec.unstable == UnstableCandidates::kExclude
                          ? "candidates with a stable A(z); unstable candidates are excluded"
                          : "stable candidates and unstable ones stabilized by reflecting their poles into the unit circle") +
                     (spec.pole_margin > 0.0 ? " (stable: every pole within the radius 1 - " + std::to_string(spec.pole_margin) + ")" : std::string()) +
                     "; ties (output errors within 1e-12 of the larger or of the target's RMS) go to fewer parameters, then to smaller d. Rank-deficient (over-parameterized) fits are not ranked.";
  if (r.found) {
    DeltaFModel fitted = refit(r.best.d, r.best.m, r.best.n);
    r.best_model = r.best.stabilized ? reflect_unstable_poles(fitted, spec.pole_margin) : fitted;
    r.best_model.input = kind;
  }
}

}  // namespace

bool DeltaFCandidate::ranked() const { return !rank_deficient && std::isfinite(output_error_rms); }

Signal DeltaFModel::apply(const Signal& x) const {
  require_sample_time(x, sample_time_s, "signal");
  // G(z) = B(z^{-1})/A(z^{-1}) in descending powers of z, both padded to max(m, n) + 1.
  const Eigen::Index L = std::max(b.size(), a.size());
  Eigen::VectorXd num = Eigen::VectorXd::Zero(L), den = Eigen::VectorXd::Zero(L);
  num.head(b.size()) = b;
  den.head(a.size()) = a;
  if (num.cwiseAbs().maxCoeff() == 0.0) return Signal::zeros(x.length(), x.channels(), x.sample_time_s());
  return shift_forward(filter_causal(TransferFunction::discrete(num, den, sample_time_s), x), d);
}

Eigen::VectorXcd DeltaFModel::frequency_response(const Eigen::Ref<const Eigen::VectorXd>& frequencies_hz) const {
  Eigen::VectorXcd h(frequencies_hz.size());
  for (Eigen::Index i = 0; i < frequencies_hz.size(); ++i) {
    const std::complex<double> zinv = std::polar(1.0, -2.0 * M_PI * frequencies_hz(i) * sample_time_s);
    std::complex<double> B = 0.0, A = 0.0, p = 1.0;
    for (Eigen::Index k = 0; k < std::max(b.size(), a.size()); ++k, p *= zinv) {
      if (k < b.size()) B += b(k) * p;
      if (k < a.size()) A += a(k) * p;
    }
    h(i) = std::polar(1.0, 2.0 * M_PI * frequencies_hz(i) * sample_time_s * d) * B / A;
  }
  return h;
}

bool DeltaFModel::is_stable() const { return schur_cohn_stable(a); }

bool schur_cohn_stable(const Eigen::Ref<const Eigen::VectorXd>& a) {
  FFTUNE_CHECK_ARG(a.size() >= 1 && a(0) != 0.0, "a", "the polynomial must have a non-zero leading coefficient");
  // In place, in one buffer (on the stack up to the search's orders): the search tests every
  // candidate, and an allocation per step was most of its calls to malloc, which the search's
  // threads contend for when they share an allocator arena.
  std::array<double, kMaxOrder + 1> small;
  std::vector<double> large;
  double* p = small.data();
  if (a.size() > static_cast<Eigen::Index>(small.size())) {
    large.resize(static_cast<std::size_t>(a.size()));
    p = large.data();
  }
  for (Eigen::Index i = 0; i < a.size(); ++i) p[i] = a(i) / a(0);
  for (Eigen::Index n = a.size() - 1; n >= 1; --n) {
    const double k = p[n];  // reflection coefficient
    if (!(std::abs(k) < 1.0)) return false;
    // p_i ← (p_i − k p_{n−i}) / (1 − k²) for i < n, each pair (i, n − i) from its old values.
    const double s = 1.0 - k * k;
    p[0] = (p[0] - k * p[n]) / s;
    for (Eigen::Index i = 1; 2 * i <= n; ++i) {
      const Eigen::Index j = n - i;
      const double pi = p[i], pj = p[j];
      p[i] = (pi - k * pj) / s;
      if (j != i) p[j] = (pj - k * pi) / s;
    }
  }
  return true;
}

void validate(const DeltaFSearchSpec& spec, Eigen::Index samples) {
  FFTUNE_CHECK_ARG(std::isfinite(spec.pole_margin) && spec.pole_margin >= 0.0 && spec.pole_margin < 1.0, "pole_margin",
                   "must be in [0, 1), got " + std::to_string(spec.pole_margin));
  auto range = [](const char* field, int lo, int hi, int lo_bound) {
    FFTUNE_CHECK_ARG(lo <= hi, field, std::string("empty range [") + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    FFTUNE_CHECK_ARG(lo >= lo_bound && hi <= kMaxOrder, field,
                     std::string("range [") + std::to_string(lo) + ", " + std::to_string(hi) + "] must lie within [" +
                         std::to_string(lo_bound) + ", " + std::to_string(kMaxOrder) + "]");
  };
  range("m", spec.m_min, spec.m_max, 0);
  range("n", spec.n_min, spec.n_max, 0);
  FFTUNE_CHECK_ARG(spec.d_min <= spec.d_max, "d",
                   "empty range [" + std::to_string(spec.d_min) + ", " + std::to_string(spec.d_max) + "]");
  const Eigen::Index dmax_abs = std::max(std::abs(spec.d_min), std::abs(spec.d_max));
  FFTUNE_CHECK_ARG(4 * dmax_abs < samples, "d",
                   "|d| up to " + std::to_string(dmax_abs) + " is too large for " + std::to_string(samples) + " samples (|d| < N/4)");
  const Eigen::Index params = spec.n_max + spec.m_max + 1;
  FFTUNE_CHECK_ARG(params < samples, "m",
                   "the largest model has " + std::to_string(params) + " parameters (n_max + m_max + 1) but the data has only " +
                       std::to_string(samples) + " samples");
  const Eigen::Index columns = spec.n_max + (spec.d_max - spec.d_min + spec.m_max + 1) + 1;
  FFTUNE_CHECK_ARG(columns <= samples, "d",
                   "the search needs " + std::to_string(columns) + " distinct regressor columns but the data has only " +
                       std::to_string(samples) + " samples");
}

DeltaFSearchResult search_deltaf(const Signal& target, const Signal& input, DeltaFInput input_kind, const DeltaFSearchSpec& spec) {
  const Data data = prepare(target, input);
  const Eigen::Index N = data.t.size();
  validate(spec, N);
  const int Na = spec.n_max, M = spec.m_max;
  const int s_min = spec.d_min - M, s_max = spec.d_max;
  const int n_shifts = s_max - s_min + 1;
  const Eigen::Index K = Na + n_shifts + 1;
  auto lag_col = [](int k) { return static_cast<Eigen::Index>(k - 1); };
  auto shift_col = [&](int s) { return static_cast<Eigen::Index>(Na + (s - s_min)); };
  const Eigen::Index target_col = K - 1;

  // Every distinct column, scaled to unit norm (zero columns, e.g. shifts past the data, stay).
  Eigen::VectorXd norms(K);
  for (int k = 1; k <= Na; ++k) norms(lag_col(k)) = k < N ? data.t.head(N - k).norm() : 0.0;
  for (int s = s_min; s <= s_max; ++s) {
    const Eigen::Index a = std::max<Eigen::Index>(0, s), b = std::min<Eigen::Index>(N, N + s);  // x(i + s) for i + s in [0, N)
    norms(shift_col(s)) = b > a ? data.x.segment(a, b - a).norm() : 0.0;
  }
  norms(target_col) = data.t.norm();
  Eigen::VectorXd inverse(K);
  for (Eigen::Index j = 0; j < K; ++j) inverse(j) = norms(j) > 0.0 ? 1.0 / norms(j) : 1.0;
  const auto stop_if_asked = [&spec] {
    if (spec.keep_going && !spec.keep_going()) throw Cancelled();
  };
  // R by row blocks: for any subset S of columns, min ‖C_S θ − c_t‖ = min ‖R_S θ − r_t‖, and the
  // R of [R_so_far; next rows] is the R of all rows so far (TSQR).
  const Eigen::Index row_count = row_block(K);
  Eigen::MatrixXd stack(K + row_count, K);
  Eigen::Index have = 0;  // rows of stack holding R so far
  for (Eigen::Index r0 = 0; r0 < N; r0 += row_count) {
    stop_if_asked();
    const Eigen::Index rows = std::min(row_count, N - r0);
    for (Eigen::Index i = 0; i < rows; ++i) {
      const Eigen::Index row = r0 + i;
      auto out = stack.row(have + i);
      for (int k = 1; k <= Na; ++k) out(lag_col(k)) = row >= k ? data.t(row - k) : 0.0;
      for (int s = s_min; s <= s_max; ++s) {
        const Eigen::Index at = row + s;
        out(shift_col(s)) = at >= 0 && at < N ? data.x(at) : 0.0;
      }
      out(target_col) = data.t(row);
    }
    stack.middleRows(have, rows).array().rowwise() *= inverse.transpose().array();
    Eigen::Ref<Eigen::MatrixXd> used = stack.topRows(have + rows);
    Eigen::HouseholderQR<Eigen::Ref<Eigen::MatrixXd>> qr(used);
    have = std::min(K, have + rows);
    stack.topRows(have).triangularView<Eigen::StrictlyLower>().setZero();
  }
  Eigen::MatrixXd R = stack.topRows(K).triangularView<Eigen::Upper>();
  stack.resize(0, 0);
  const Eigen::VectorXd rt = R.col(target_col);
  const double t_norm = norms(target_col);

  // Set once keep_going says stop: every task and batch then returns, and the search throws.
  std::atomic<bool> cancelled{false};
  const auto asked_to_stop = [&] {
    if (cancelled.load(std::memory_order_relaxed)) return true;
    if (spec.keep_going && !spec.keep_going()) cancelled = true;
    return cancelled.load(std::memory_order_relaxed);
  };
  // The candidates of one (d, n), in m order; the (d, n) are independent (threads share R, rt).
  auto search_dn = [&](int d, int n, std::vector<DeltaFCandidate>& out) {
    // Columns in nesting order: target lags 1…n, then x(i+d), x(i+d−1), …, x(i+d−M).
    const int q = n + M + 1;
    Eigen::MatrixXd block(K, q);
    Eigen::VectorXd col_norm(q);
    for (int k = 1; k <= n; ++k) {
      block.col(k - 1) = R.col(lag_col(k));
      col_norm(k - 1) = norms(lag_col(k));
    }
    for (int k = 0; k <= M; ++k) {
      block.col(n + k) = R.col(shift_col(d - k));
      col_norm(n + k) = norms(shift_col(d - k));
    }
    Eigen::HouseholderQR<Eigen::MatrixXd> small(block);
    const Eigen::MatrixXd R2 = small.matrixQR().topRows(q).triangularView<Eigen::Upper>();
    const Eigen::VectorXd qt = small.householderQ().transpose() * rt;
    // Suffix sums of qt² give every prefix's residual.
    Eigen::VectorXd tail(K + 1);
    tail(K) = 0.0;
    for (Eigen::Index i = K - 1; i >= 0; --i) tail(i) = tail(i + 1) + qt(i) * qt(i);
    // First column (in order) that is within tolerance of the span of those before it.
    int first_deficient = q;
    for (int j = 0; j < q; ++j) {
      if (std::abs(R2(j, j)) < kRankTolerance || col_norm(j) == 0.0) {
        first_deficient = j;
        break;
      }
    }
    // The ranked candidates of this (d, n) are scored kLanes at a time. Only those get a
    // DeltaFModel: the others' θ and A live in the task's buffers (no allocation per candidate,
    // which parallel search threads would contend for).
    const std::size_t count_m = static_cast<std::size_t>(M - spec.m_min + 1);
    std::vector<std::size_t> pending;
    std::vector<DeltaFModel> pending_models;
    pending.reserve(count_m);
    pending_models.reserve(count_m);
    out.reserve(count_m);
    Eigen::VectorXd theta(q), a(n + 1);
    a(0) = 1.0;
    auto flush = [&] {
      const DeltaFModel* batch[kLanes];
      double errors[kLanes];
      for (std::size_t start = 0; start < pending.size(); start += kLanes) {
        if (asked_to_stop()) return;  // a batch of N-sample filters: the cancel's grain
        const int count = static_cast<int>(std::min<std::size_t>(kLanes, pending.size() - start));
        for (int l = 0; l < count; ++l) batch[l] = &pending_models[start + static_cast<std::size_t>(l)];
        output_error_rms_batch(batch, count, data, errors);
        for (int l = 0; l < count; ++l) {
          DeltaFCandidate& c = out[pending[start + static_cast<std::size_t>(l)]];
          c.output_error_rms = std::isfinite(errors[l]) ? errors[l] : kNaN;
        }
      }
    };
    for (int m = spec.m_min; m <= M; ++m) {
      const int p = n + m + 1;
      DeltaFCandidate c;
      c.d = d;
      c.m = m;
      c.n = n;
      c.rank_deficient = first_deficient < p;
      c.equation_error_rms = c.rank_deficient ? kNaN : t_norm * std::sqrt(std::max(tail(p), 0.0) / static_cast<double>(N));
      if (c.rank_deficient) {
        classify(c, a.head(1), spec.unstable, spec.pole_margin);
        out.push_back(c);
        continue;
      }
      auto th = theta.head(p);
      th = qt.head(p);
      R2.topLeftCorner(p, p).triangularView<Eigen::Upper>().solveInPlace(th);
      for (int j = 0; j < p; ++j) th(j) *= t_norm / col_norm(j);
      for (int k = 1; k <= n; ++k) a(k) = -th(k - 1);  // as model_from
      if (classify(c, a, spec.unstable, spec.pole_margin)) {
        DeltaFModel fitted = model_from(th, d, m, n, input_kind, data.sample_time_s);
        pending.push_back(out.size());
        pending_models.push_back(c.stabilized ? reflect_unstable_poles(fitted, spec.pole_margin) : std::move(fitted));
      }
      out.push_back(c);
    }
    flush();
  };
  // One task per (d, n), numbered in (d, n) order, so that the candidates come out in (d, n, m)
  // order however the tasks are shared out: 336 tasks of the default ranges, fine enough that
  // threads taking the next free task end within a small task of each other.
  const int n_count = spec.n_max - spec.n_min + 1;
  const int tasks = (spec.d_max - spec.d_min + 1) * n_count;
  std::vector<std::vector<DeltaFCandidate>> per_task(static_cast<std::size_t>(tasks));
  const auto task = [&](int i) {
    if (asked_to_stop()) return;
    search_dn(spec.d_min + i / n_count, spec.n_min + i % n_count, per_task[static_cast<std::size_t>(i)]);
  };
  if (spec.parallel_for) {
    spec.parallel_for(tasks, task);
  } else {
    for (int i = 0; i < tasks; ++i) task(i);
  }
  if (cancelled) throw Cancelled();
  DeltaFSearchResult result;
  result.candidates.reserve(static_cast<std::size_t>(tasks) * static_cast<std::size_t>(M - spec.m_min + 1));
  for (auto& block : per_task) result.candidates.insert(result.candidates.end(), block.begin(), block.end());
  summarize(result, spec, data, input_kind,
            [&](int d, int m, int n) { return fit_deltaf(target, input, input_kind, d, m, n); });
  return result;
}

namespace {

// Independent solve of one structure; rank deficiency by the same criterion as the fast path.
struct IndependentFit {
  DeltaFModel model;
  double equation_error_rms;
  bool rank_deficient;
};

IndependentFit independent_fit(const Data& data, DeltaFInput kind, int d, int m, int n) {
  const Eigen::Index N = data.t.size();
  const int p = n + m + 1;
  Eigen::MatrixXd A(N, p);
  Eigen::VectorXd scale(p);
  bool zero_column = false;
  for (int k = 1; k <= n; ++k) A.col(k - 1) = target_lag(data.t, k);
  for (int k = 0; k <= m; ++k) A.col(n + k) = input_shift(data.x, d - k);
  for (int j = 0; j < p; ++j) {
    const double nj = A.col(j).norm();
    zero_column = zero_column || nj == 0.0;
    scale(j) = nj > 0.0 ? 1.0 / nj : 1.0;
    A.col(j) *= scale(j);
  }
  const double t_norm = data.t.norm();
  const Eigen::VectorXd b = data.t / t_norm;
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(A);
  const Eigen::MatrixXd R = qr.matrixQR().topRows(p).triangularView<Eigen::Upper>();
  bool deficient = zero_column;
  for (int j = 0; j < p && !deficient; ++j) deficient = std::abs(R(j, j)) < kRankTolerance;
  IndependentFit out{};
  out.rank_deficient = deficient;
  if (deficient) {
    out.model.a = Eigen::VectorXd::Ones(1);
    out.model.b = Eigen::VectorXd::Zero(1);
    out.model.sample_time_s = data.sample_time_s;
    out.equation_error_rms = kNaN;
    return out;
  }
  Eigen::VectorXd theta = qr.solve(b);
  out.equation_error_rms = t_norm * rms(b - A * theta);
  for (int j = 0; j < p; ++j) theta(j) *= t_norm * scale(j);
  out.model = model_from(theta, d, m, n, kind, data.sample_time_s);
  return out;
}

}  // namespace

DeltaFModel fit_deltaf(const Signal& target, const Signal& input, DeltaFInput input_kind, int d, int m, int n) {
  const Data data = prepare(target, input);
  DeltaFSearchSpec spec{d, d, m, m, n, n, UnstableCandidates::kExclude};
  validate(spec, data.t.size());
  IndependentFit fit = independent_fit(data, input_kind, d, m, n);
  FFTUNE_CHECK_ARG(!fit.rank_deficient, "m",
                   "the regressor of (d, m, n) = (" + std::to_string(d) + ", " + std::to_string(m) + ", " + std::to_string(n) +
                       ") is rank deficient: the model is over-parameterized for this data");
  return fit.model;
}

DeltaFSearchResult search_deltaf_independent(const Signal& target, const Signal& input, DeltaFInput input_kind,
                                             const DeltaFSearchSpec& spec) {
  const Data data = prepare(target, input);
  validate(spec, data.t.size());
  DeltaFSearchResult result;
  for (int d = spec.d_min; d <= spec.d_max; ++d) {
    for (int n = spec.n_min; n <= spec.n_max; ++n) {
      for (int m = spec.m_min; m <= spec.m_max; ++m) {
        IndependentFit fit = independent_fit(data, input_kind, d, m, n);
        DeltaFCandidate c;
        c.d = d;
        c.m = m;
        c.n = n;
        c.equation_error_rms = fit.equation_error_rms;
        c.rank_deficient = fit.rank_deficient;
        score(c, fit.model, data, spec.unstable, spec.pole_margin);
        result.candidates.push_back(c);
      }
    }
  }
  summarize(result, spec, data, input_kind,
            [&](int d, int m, int n) { return fit_deltaf(target, input, input_kind, d, m, n); });
  return result;
}

DeltaFSearchCost deltaf_search_cost(const DeltaFSearchSpec& spec, Eigen::Index samples, int threads) {
  DeltaFSearchCost c;
  const double N = static_cast<double>(samples);
  const double M = spec.m_max, Na = spec.n_max;
  const double K = Na + (static_cast<double>(spec.d_max) - spec.d_min + M + 1) + 1;
  c.columns = static_cast<Eigen::Index>(K);
  const double block = std::max(K, 1024.0);
  const double q_max = Na + M + 1;
  const double workers = std::max(1, threads);
  const double d_count = static_cast<double>(spec.d_max) - spec.d_min + 1, n_count = static_cast<double>(spec.n_max) - spec.n_min + 1;
  const double candidates = d_count * n_count * (M - spec.m_min + 1);
  // Heap: the signals (prepare's copies), the stacked block and its QR's coefficients, R, then per
  // worker the (d, n) block with its QR copy and R₂, the kLanes output buffers of N samples, and
  // the candidate lists (per task and merged).
  c.bytes = 8.0 * (2.0 * N + (K + block + 2.0) * K + K * K + 2.0 * K) +
            workers * 8.0 * (2.0 * K * q_max + q_max * q_max + 4.0 * K + kLanes * N + 4.0 * N) + 2.0 * 64.0 * candidates;
  // Flops: the blocks' QRs (2 (K + b) K² each), the (d, n) QRs (2 K q²) and Qᵀ r (4 K q), and
  // every candidate's output error (its filter over N samples, 2 (m + n + 1) per sample).
  double per_dn = 0.0;
  for (int n = spec.n_min; n <= spec.n_max; ++n) per_dn += 2.0 * K * (n + M + 1) * (n + M + 1) + 4.0 * K * (n + M + 1);
  double filters = 0.0;
  for (int n = spec.n_min; n <= spec.n_max; ++n)
    for (int m = spec.m_min; m <= spec.m_max; ++m) filters += 2.0 * N * (m + n + 1);
  c.flops = std::ceil(N / block) * 2.0 * (K + block) * K * K + d_count * per_dn + d_count * filters;
  return c;
}

std::optional<DeltaFCandidate> first_flat_d(const DeltaFSearchResult& result, double tolerance) {
  FFTUNE_CHECK_ARG(tolerance >= 0.0 && std::isfinite(tolerance), "tolerance", "must be >= 0");
  double floor = std::numeric_limits<double>::infinity();
  for (const DeltaFCandidate& c : result.best_per_d)
    if (c.ranked()) floor = std::min(floor, c.output_error_rms);
  if (!std::isfinite(floor)) return std::nullopt;
  for (const DeltaFCandidate& c : result.best_per_d)  // ordered by d
    if (c.ranked() && c.output_error_rms <= (1.0 + tolerance) * floor) return c;
  return std::nullopt;
}

}  // namespace fftune
