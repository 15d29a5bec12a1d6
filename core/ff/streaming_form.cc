#include "core/ff/streaming_form.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/common/error.h"

namespace fftune {

namespace {

StreamingPath gain_path(BasisTerm term, int delay, double gain, double T) {
  StreamingPath p;
  p.role = "basis";
  p.term = term;
  p.input = static_cast<int>(term);
  p.delay = delay;
  p.filter = sos_from_roots(Eigen::VectorXcd(0), Eigen::VectorXcd(0), gain, 0, T);
  return p;
}

double response_error(const SosFilter& sections, const StateSpace& g) {
  const double T = sections.sample_time_s;
  // Log-spaced from 1e-6 of the sample rate (near-DC poles decide the step response) to just
  // below Nyquist, and DC itself.
  Eigen::VectorXd f(257);
  f(0) = 0.0;
  for (Eigen::Index k = 1; k < f.size(); ++k)
    f(k) = 0.499 / T * std::pow(10.0, -5.7 * static_cast<double>(f.size() - 1 - k) / static_cast<double>(f.size() - 2));
  const Eigen::VectorXcd h = g.frequency_response_siso(f), hs = sections.frequency_response(f);
  // Pointwise: a reference's energy sits where |H| is far below its peak (an inverse's gain
  // grows with frequency), so an error small against the peak can be 10 % of u_ff.
  const double floor = 1e-12 * h.cwiseAbs().maxCoeff();
  double worst = 0.0;
  for (Eigen::Index k = 0; k < f.size(); ++k) worst = std::max(worst, std::abs(hs(k) - h(k)) / std::max(std::abs(h(k)), floor));
  if (!std::isfinite(worst)) return std::numeric_limits<double>::infinity();
  return worst;
}

}  // namespace

double StreamingFeedforward::form_error() const {
  double worst = 0.0;
  for (const StreamingPath& p : paths) worst = std::max(worst, p.form_error);
  return worst;
}

bool StreamingFeedforward::is_stable() const {
  return std::all_of(paths.begin(), paths.end(), [](const StreamingPath& p) { return p.filter.is_stable(); });
}

StreamingFeedforward streaming_form(const FeedforwardController& c) {
  StreamingFeedforward f;
  f.kind = c.kind();
  f.sample_time_s = c.sample_time_s();
  const double T = c.sample_time_s();
  if (const auto& s = c.signal()) {
    f.table = s->channel(0);
    return f;
  }
  if (const auto& m = c.mdi_part()) {
    StreamingPath p;
    p.role = "mdi";
    p.input = 0;
    p.filter = sos_from_zpk(m->model.g0);
    p.form_error = response_error(p.filter, m->model.g0_system());
    p.fir = m->theta;
    f.paths.push_back(std::move(p));
    return f;
  }
  if (const auto& inv = c.inverse()) {
    f.preview = inv->preview_steps();
    StreamingPath p;
    p.role = c.kind();
    p.input = 0;
    p.filter = sos_from_zpk(inv->causal());
    p.form_error = response_error(p.filter, inv->realization());
    f.paths.push_back(std::move(p));
    return f;
  }
  const auto& deltaf = c.deltaf();
  f.preview = deltaf ? std::max(0, deltaf->d) : 0;
  const bool planned = c.basis_spec().alignment == BasisAlignment::kPlanned;
  for (std::size_t t = 0; t < c.basis_spec().terms.size(); ++t) {
    const BasisTerm term = c.basis_spec().terms[t];
    const int delay = f.preview + (planned ? 0 : static_cast<int>(term));
    f.paths.push_back(gain_path(term, delay, c.coefficients()(static_cast<Eigen::Index>(t)), T));
  }
  if (deltaf) {
    StreamingPath p;
    p.role = "deltaf";
    p.input = deltaf->input == DeltaFInput::kSnap ? 4 : 2;
    p.delay = f.preview - deltaf->d;
    try {
      p.filter = sos_from_polynomials(deltaf->b, deltaf->a, T);
    } catch (const InvalidArgument& e) {
      throw InvalidArgument("deltaf", e.reason());
    }
    f.paths.push_back(std::move(p));
  }
  return f;
}

Eigen::VectorXd run_streaming(const StreamingFeedforward& f, const Reference& reference) {
  FFTUNE_CHECK_ARG(reference.channels() == 1, "reference",
                   "feedforward controllers are SISO; the reference has " + std::to_string(reference.channels()) + " channels");
  const Eigen::Index N = reference.length();
  if (f.table) return *f.table;
  const Eigen::Index P = f.preview, M = N + P;
  // u_ext(i) = what step i returns, u_ff(i − P); the paths summed in order, as the C file does.
  Eigen::VectorXd u = Eigen::VectorXd::Zero(M);
  for (const StreamingPath& p : f.paths) {
    // d_input(i − delay), i = 0 … M − 1: zero before the start, the last sample held after the end.
    const Eigen::VectorXd d = reference.derivative(p.input).channel(0);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(M);
    for (Eigen::Index i = p.delay; i < M; ++i) x(i) = N > 0 ? d(std::min(i - p.delay, N - 1)) : 0.0;
    Eigen::VectorXd w = sos_filter(p.filter, x);
    if (p.fir.size() > 0) {
      Eigen::VectorXd y(M);
      for (Eigen::Index i = 0; i < M; ++i) {
        double acc = 0.0;
        for (Eigen::Index j = 0; j < p.fir.size() && j <= i; ++j) acc += p.fir(j) * w(i - j);
        y(i) = acc;
      }
      w = std::move(y);
    }
    u += w;
  }
  return u.tail(N);
}

}  // namespace fftune
