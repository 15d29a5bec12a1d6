#include "core/lti/delay.h"

#include <vector>

#include "core/common/error.h"

namespace fftune {

StateSpace delay_chain(int samples, int channels, TimeBase time_base) {
  FFTUNE_CHECK_ARG(samples >= 0, "samples", "must be >= 0, got " + std::to_string(samples));
  FFTUNE_CHECK_ARG(channels >= 1, "channels", "must be >= 1, got " + std::to_string(channels));
  FFTUNE_CHECK_ARG(time_base.is_discrete(), "time_base", "a delay in samples needs a discrete time base");
  const int n = samples * channels;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n), B = Eigen::MatrixXd::Zero(n, channels), C = Eigen::MatrixXd::Zero(channels, n);
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(channels, channels);
  if (samples == 0) D.setIdentity();
  for (int c = 0; c < channels && samples > 0; ++c) {
    const int o = c * samples;
    B(o, c) = 1.0;
    for (int i = 1; i < samples; ++i) A(o + i, o + i - 1) = 1.0;
    C(c, o + samples - 1) = 1.0;
  }
  return StateSpace(A, B, C, D, time_base);
}

namespace {

/// The only index i in `alive` with v(i) ≠ 0, or −1 (none, or more than one).
int single_nonzero(const Eigen::VectorXd& v, const std::vector<int>& alive) {
  int found = -1;
  for (const int i : alive) {
    if (v(i) == 0.0) continue;
    if (found >= 0) return -1;
    found = i;
  }
  return found;
}

bool row_is_zero(const Eigen::MatrixXd& A, int row, const std::vector<int>& alive) {
  for (const int j : alive) {
    if (A(row, j) != 0.0) return false;
  }
  return true;
}

bool column_is_zero(const Eigen::MatrixXd& A, int column, const std::vector<int>& alive) {
  for (const int i : alive) {
    if (A(i, column) != 0.0) return false;
  }
  return true;
}

}  // namespace

DelayFactor factor_delay(const StateSpace& siso) {
  FFTUNE_CHECK_ARG(siso.is_siso() && siso.time_base().is_discrete(), "system", "factor_delay needs a discrete SISO system");
  const Eigen::MatrixXd& A = siso.A();
  Eigen::VectorXd b = siso.B().col(0);
  Eigen::VectorXd c = siso.C().row(0).transpose();
  double d = siso.D()(0, 0);
  std::vector<int> alive(static_cast<std::size_t>(siso.states()));
  for (int i = 0; i < siso.states(); ++i) alive[static_cast<std::size_t>(i)] = i;
  int samples = 0;
  while (d == 0.0 && !alive.empty()) {
    if (const int p = single_nonzero(b, alive); p >= 0 && row_is_zero(A, p, alive)) {  // x_p[t] = b_p u[t−1]
      const double bp = b(p);
      std::erase(alive, p);
      for (const int i : alive) b(i) = A(i, p) * bp;
      d = c(p) * bp;
    } else if (const int q = single_nonzero(c, alive); q >= 0 && column_is_zero(A, q, alive)) {  // y[t] = c_q x_q[t]
      const double cq = c(q);
      std::erase(alive, q);
      for (const int j : alive) c(j) = cq * A(q, j);
      d = cq * b(q);
    } else {
      break;
    }
    ++samples;
  }
  if (samples == 0) return {0, siso};
  const auto n = static_cast<Eigen::Index>(alive.size());
  Eigen::MatrixXd Ar(n, n), Br(n, 1), Cr(1, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const int si = alive[static_cast<std::size_t>(i)];
    Br(i, 0) = b(si);
    Cr(0, i) = c(si);
    for (Eigen::Index j = 0; j < n; ++j) Ar(i, j) = A(si, alive[static_cast<std::size_t>(j)]);
  }
  return {samples, StateSpace(Ar, Br, Cr, Eigen::MatrixXd::Constant(1, 1, d), siso.time_base())};
}

}  // namespace fftune
