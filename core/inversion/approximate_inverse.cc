#include "core/inversion/approximate_inverse.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <vector>

#include <Eigen/QR>

#include "core/common/error.h"
#include "core/common/format.h"
#include "core/inversion/stable_inversion.h"
#include "core/lti/conversions.h"
#include "core/lti/delay.h"
#include "core/lti/interconnect.h"
#include "core/lti/polynomial.h"
#include "core/lti/spectral_split.h"

namespace fftune {
namespace {

using Complex = std::complex<double>;

/// ∏(1 − z_i): B_u(1) for monic B_u (real for conjugate-closed roots).
double value_at_one(const Eigen::VectorXcd& roots) {
  Complex v = 1.0;
  for (Eigen::Index i = 0; i < roots.size(); ++i) v *= (1.0 - roots(i));
  return v.real();
}

/// ∏(−z_i) (real for conjugate-closed roots).
double product_of_negated(const Eigen::VectorXcd& roots) {
  Complex v = 1.0;
  for (Eigen::Index i = 0; i < roots.size(); ++i) v *= -roots(i);
  return v.real();
}

/// Builds z^p G(z) from the roots of the numerator and denominator of an improper F, where
/// p = #num − #den ≥ 0 poles at the origin are added to make G proper.
PreviewFilter make_preview(const Eigen::VectorXcd& num_roots, const Eigen::VectorXcd& den_roots, double gain,
                           double sample_time_s) {
  const Eigen::Index p = std::max<Eigen::Index>(0, num_roots.size() - den_roots.size());
  const Eigen::VectorXcd den = concatenate_roots({den_roots, Eigen::VectorXcd::Zero(p)});
  return PreviewFilter(Zpk(num_roots, den, gain, TimeBase::discrete(sample_time_s)), static_cast<int>(p));
}

void require_invertible(const ZeroFactorization& f) {
  FFTUNE_CHECK_ARG(f.relative_degree >= 0, "plant", "is improper (more zeros than poles)");
}

/// Reciprocals 1/z_u (z_u ≠ 0 since |z_u| ≥ radius > 0).
Eigen::VectorXcd reciprocals(const Eigen::VectorXcd& roots) { return roots.cwiseInverse(); }

}  // namespace

ZeroFactorization factorize_zeros(const Zpk& plant, double radius) {
  FFTUNE_CHECK_ARG(plant.time_base().is_discrete(), "plant", "approximate inversion needs a discrete-time plant");
  FFTUNE_CHECK_ARG(plant.gain() != 0.0, "plant", "has zero gain: nothing to invert");
  FFTUNE_CHECK_ARG(radius > 0.0 && std::isfinite(radius), "radius", "must be finite and > 0");
  std::vector<Complex> stable, unstable;
  for (Eigen::Index i = 0; i < plant.zeros().size(); ++i) {
    (std::abs(plant.zeros()(i)) < radius ? stable : unstable).push_back(plant.zeros()(i));
  }
  auto to_vector = [](const std::vector<Complex>& v) {
    Eigen::VectorXcd out(static_cast<Eigen::Index>(v.size()));
    for (std::size_t i = 0; i < v.size(); ++i) out(static_cast<Eigen::Index>(i)) = v[i];
    return out;
  };
  return ZeroFactorization{to_vector(stable), to_vector(unstable), plant.poles(), plant.gain(), plant.relative_degree(),
                           plant.time_base().sample_time_s()};
}

PreviewFilter nmpzitc(const Zpk& plant, double radius) {
  const ZeroFactorization f = factorize_zeros(plant, radius);
  require_invertible(f);
  return make_preview(f.poles, f.stable_zeros, 1.0 / (f.gain * value_at_one(f.unstable_zeros)), f.sample_time_s);
}

PreviewFilter zpetc(const Zpk& plant, double radius) {
  const ZeroFactorization f = factorize_zeros(plant, radius);
  require_invertible(f);
  // B_u(z^{-1}) = ∏(z^{-1} − z_u) = z^{-nu} ∏(1 − z_u z) = z^{-nu} ∏(−z_u) ∏(z − 1/z_u).
  const Eigen::Index nu = f.unstable_zeros.size();
  const double bu1 = value_at_one(f.unstable_zeros);
  const double gain = product_of_negated(f.unstable_zeros) / (f.gain * bu1 * bu1);
  const Eigen::VectorXcd num = concatenate_roots({f.poles, reciprocals(f.unstable_zeros)});
  const Eigen::VectorXcd den = concatenate_roots({f.stable_zeros, Eigen::VectorXcd::Zero(nu)});
  return make_preview(num, den, gain, f.sample_time_s);
}

PreviewFilter zmetc(const Zpk& plant, double radius) {
  const ZeroFactorization f = factorize_zeros(plant, radius);
  require_invertible(f);
  // B_u*(z) = ∏(1 − z_u z) = ∏(−z_u) ∏(z − 1/z_u).
  const double gain = 1.0 / (f.gain * product_of_negated(f.unstable_zeros));
  const Eigen::VectorXcd den = concatenate_roots({f.stable_zeros, reciprocals(f.unstable_zeros)});
  return make_preview(f.poles, den, gain, f.sample_time_s);
}

Zpk siso_zpk(const StateSpace& plant) {
  FFTUNE_CHECK_ARG(plant.is_siso(), "plant", "approximate inverses (ZPETC, ZMETC, NMPZITC) are SISO");
  return to_zpk(plant);
}

// ---------------------------------------------------------------------------------------------
// State space.

namespace {

constexpr double kClusterDistance = 1e-3;  // relative, single linkage
constexpr double kOnCircle = 1e-6;         // | |mean| − 1 | of a cluster on the unit circle
constexpr double kNearMinusOne = 1e-3;     // |mean + 1| of a cluster taken as zeros at z = −1

/// Cluster index of each eigenvalue (single linkage at kClusterDistance · max(1, |λ|)).
std::vector<int> clusters(const Eigen::VectorXcd& ev) {
  const Eigen::Index n = ev.size();
  std::vector<int> parent(static_cast<std::size_t>(n));
  std::iota(parent.begin(), parent.end(), 0);
  const auto find = [&](int i) {
    while (parent[static_cast<std::size_t>(i)] != i) i = parent[static_cast<std::size_t>(i)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
    return i;
  };
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = i + 1; j < n; ++j)
      if (std::abs(ev(i) - ev(j)) <= kClusterDistance * std::max({1.0, std::abs(ev(i)), std::abs(ev(j))}))
        parent[static_cast<std::size_t>(find(static_cast<int>(i)))] = find(static_cast<int>(j));
  std::vector<int> id(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) id[static_cast<std::size_t>(i)] = find(static_cast<int>(i));
  return id;
}

/// Which zeros stay uncancelled, and their values with on-circle clusters put on the circle.
struct ZeroChoice {
  std::vector<char> uncancelled;
  Eigen::VectorXcd value;  // per eigenvalue: itself, or the on-circle cluster's point
};

ZeroChoice choose_zeros(const Eigen::VectorXcd& ev, double radius) {
  const Eigen::Index n = ev.size();
  const std::vector<int> id = clusters(ev);
  ZeroChoice out{std::vector<char>(static_cast<std::size_t>(n), 0), ev};
  for (Eigen::Index i = 0; i < n; ++i) {
    const int c = id[static_cast<std::size_t>(i)];
    if (c != i) continue;  // each cluster once, at its root
    std::complex<double> mean = 0.0;
    double largest = 0.0;
    int members = 0;
    for (Eigen::Index j = 0; j < n; ++j) {
      if (id[static_cast<std::size_t>(j)] != c) continue;
      mean += ev(j);
      largest = std::max(largest, std::abs(ev(j)));
      ++members;
    }
    mean /= static_cast<double>(members);
    const bool at_nyquist = std::abs(mean + 1.0) <= kNearMinusOne;
    const bool on_circle = std::abs(std::abs(mean) - 1.0) <= kOnCircle;
    if (!at_nyquist && !on_circle && largest < radius) continue;
    std::complex<double> point = at_nyquist ? -1.0 : mean / std::abs(mean);
    if (std::abs(point.imag()) <= kOnCircle) point = point.real() > 0 ? 1.0 : -1.0;
    for (Eigen::Index j = 0; j < n; ++j) {
      if (id[static_cast<std::size_t>(j)] != c) continue;
      out.uncancelled[static_cast<std::size_t>(j)] = 1;
      if (at_nyquist || on_circle) out.value(j) = point;
    }
  }
  // Closed under conjugation, exactly: the members of a multiple zero are conjugate only to the
  // cluster's accuracy (1e-5 for a triple), so each complex choice is paired with the eigenvalue
  // nearest its conjugate (chosen with it) and the two are made exact conjugates.
  std::vector<char> paired(static_cast<std::size_t>(n), 0);
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!out.uncancelled[static_cast<std::size_t>(i)] || paired[static_cast<std::size_t>(i)]) continue;
    if (std::abs(out.value(i).imag()) <= 1e-9 * std::abs(out.value(i))) {
      out.value(i) = out.value(i).real();
      continue;
    }
    Eigen::Index partner = -1;
    for (Eigen::Index j = 0; j < n; ++j) {
      if (j == i || paired[static_cast<std::size_t>(j)]) continue;
      if (partner < 0 || std::abs(ev(j) - std::conj(ev(i))) < std::abs(ev(partner) - std::conj(ev(i)))) partner = j;
    }
    if (partner < 0) continue;  // cannot happen for the eigenvalues of a real matrix
    const std::complex<double> mid = 0.5 * (out.value(i) + std::conj(out.value(partner)));
    out.uncancelled[static_cast<std::size_t>(partner)] = 1;
    out.value(i) = mid;
    out.value(partner) = std::conj(mid);
    paired[static_cast<std::size_t>(i)] = paired[static_cast<std::size_t>(partner)] = 1;
  }
  return out;
}

/// The FIR t_0 + t_1 z^{-1} + … + t_q z^{-q} as a shift chain.
StateSpace fir(const Eigen::VectorXd& taps, const TimeBase& tb) {
  const Eigen::Index q = taps.size() - 1;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(q, q), B = Eigen::MatrixXd::Zero(q, 1), C(1, q);
  if (q > 0) {
    B(0, 0) = 1.0;
    if (q > 1) A.block(1, 0, q - 1, q - 1).setIdentity();
    C.row(0) = taps.tail(q).transpose();
  }
  return StateSpace(A, B, C, Eigen::MatrixXd::Constant(1, 1, taps(0)), tb);
}

std::string describe_zero(std::complex<double> z, double T) {
  const double f = std::abs(std::arg(z)) / (2.0 * std::numbers::pi * T);
  std::string where = std::abs(z.imag()) == 0.0 ? "z = " + format_number(z.real())
                                                : "z = " + format_number(z.real()) + " ± " + format_number(std::abs(z.imag())) + "j";
  return where + ", " + format_number(f) + " Hz";
}

/// A zero of z_u at z = 1 (exactly, after the on-circle snap) or numerically there.
void require_no_zero_at_dc(const CancellableInverse& inv) {
  for (Eigen::Index i = 0; i < inv.uncancelled_zeros.size(); ++i) {
    FFTUNE_CHECK_ARG(std::abs(inv.uncancelled_zeros(i) - 1.0) > kOnCircle, "plant",
                     "has a zero on the unit circle at 0 Hz (z = 1): its inverse does not exist (NMPZITC and ZPETC keep the "
                     "gain at 0 Hz, which is zero)");
  }
}

}  // namespace

double CancellableInverse::uncancelled_at_one() const { return uncancelled_polynomial.sum(); }

CancellableInverse cancellable_inverse(const StateSpace& plant, double radius) {
  FFTUNE_CHECK_ARG(plant.is_siso() && plant.time_base().is_discrete(), "plant", "approximate inversion needs a discrete SISO plant");
  FFTUNE_CHECK_ARG(radius > 0.0 && std::isfinite(radius), "radius", "must be finite and > 0");
  const TimeBase tb = plant.time_base();
  const DelayFactor delay = factor_delay(plant);
  const DelayedInverse delayed = delayed_inverse(delay.rest);  // balanced; throws InvalidArgument("plant")
  const StateSpace& H = delayed.filter;
  const int r_rest = delayed.preview_steps(0);
  CancellableInverse out{H, delay.samples + r_rest, Eigen::VectorXcd(0), Eigen::VectorXd::Ones(1), 0, 1.0 / H.D()(0, 0), 0.0, 0.0};
  // H's poles: the n − r zeros of the rest, and r at the origin (never chosen: |0| < radius).
  // One ordered Schur form of A_H gives the choice and the invariant subspace W_c of the cancelled.
  ZeroChoice choice;
  const Eigen::MatrixXd Wc = invariant_subspace(H.A(), [&](const Eigen::VectorXcd& ev) {
    choice = choose_zeros(ev, radius);
    std::vector<char> keep = choice.uncancelled;
    for (char& k : keep) k = !k;
    return keep;
  });
  std::vector<std::complex<double>> zu;
  for (std::size_t i = 0; i < choice.uncancelled.size(); ++i)
    if (choice.uncancelled[i]) zu.push_back(choice.value(static_cast<Eigen::Index>(i)));
  const Eigen::Index n = H.states(), nc = Wc.cols(), nu = n - nc;
  out.uncancelled_zeros = sort_conjugate_pairs(Eigen::Map<const Eigen::VectorXcd>(zu.data(), static_cast<Eigen::Index>(zu.size())), "zeros");
  out.cancelled_zeros = static_cast<int>(nc) - r_rest;
  if (nu == 0) return out;
  // The orthogonal basis Q = [W_c W_u] makes A_H block upper triangular: [A_cc A_cu; 0 A_uu].
  Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(n, n);
  if (nc > 0) {
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(Wc);
    Q = qr.householderQ() * Eigen::MatrixXd::Identity(n, n);
    Q.leftCols(nc) = Wc;
  }
  Eigen::MatrixXd A = Q.transpose() * H.A() * Q;
  const Eigen::MatrixXd Bt = Q.transpose() * H.B(), Ct = H.C() * Q;
  out.dropped_coupling = A.bottomLeftCorner(nu, nc).norm() / std::max(H.A().norm(), 1e-300);
  const Eigen::MatrixXd Acc = A.topLeftCorner(nc, nc), Acu = A.topRightCorner(nc, nu), Auu = A.bottomRightCorner(nu, nu);
  const Eigen::MatrixXd Bc = Bt.topRows(nc), Bu = Bt.bottomRows(nu), Cc = Ct.leftCols(nc), Cu = Ct.rightCols(nu);
  // χ_u = det(zI − A_uu) = z^{nu} + c_1 z^{nu−1} + … by Faddeev–LeVerrier (nu is small), with the
  // M_j that give V_j = M_{j−1} B_u; M_nu = χ_u(A_uu) is Cayley–Hamilton's residual.
  Eigen::VectorXd chi(nu + 1);
  chi(0) = 1.0;
  Eigen::MatrixXd Mj = Eigen::MatrixXd::Identity(nu, nu), V(nu, nu);
  for (Eigen::Index j = 1; j <= nu; ++j) {
    V.col(j - 1) = Mj * Bu;
    const Eigen::MatrixXd AM = Auu * Mj;
    chi(j) = -AM.trace() / static_cast<double>(j);
    Mj = AM;
    Mj.diagonal().array() += chi(j);
  }
  out.uncancelled_polynomial = chi;
  out.cayley_hamilton_residual = Mj.norm() / std::pow(1.0 + Auu.norm(), static_cast<double>(nu));
  // States [x_d (θ[k−1] … θ[k−nu]); x_c]: w = θ + c·x_d drives H_c = (A_cc, B_c, C_c, D),
  // v = V x_d the polynomial part of z^{-nu} χ_u(z) (zI − A_uu)^{-1} B_u θ.
  const Eigen::RowVectorXd c = chi.tail(nu).transpose();
  const double d = H.D()(0, 0);
  Eigen::MatrixXd As = Eigen::MatrixXd::Zero(nu + nc, nu + nc), Bs = Eigen::MatrixXd::Zero(nu + nc, 1), Cs(1, nu + nc);
  if (nu > 1) As.block(1, 0, nu - 1, nu - 1).setIdentity();
  As.bottomLeftCorner(nc, nu) = Bc * c + Acu * V;
  As.bottomRightCorner(nc, nc) = Acc;
  Bs(0, 0) = 1.0;
  Bs.bottomRows(nc) = Bc;
  Cs.leftCols(nu) = d * c + Cu * V;
  Cs.rightCols(nc) = Cc;
  out.causal = balance(StateSpace(As, Bs, Cs, H.D(), tb));
  return out;
}

PreviewFilter nmpzitc(const StateSpace& plant, double radius) {
  const CancellableInverse inv = cancellable_inverse(plant, radius);
  require_no_zero_at_dc(inv);
  const double bu1 = inv.uncancelled_at_one();
  const StateSpace& G = inv.causal;
  return PreviewFilter(StateSpace(G.A(), G.B(), G.C() / bu1, G.D() / bu1, G.time_base()),
                       inv.relative_degree + static_cast<int>(inv.uncancelled_zeros.size()));
}

PreviewFilter zpetc(const StateSpace& plant, double radius) {
  const CancellableInverse inv = cancellable_inverse(plant, radius);
  require_no_zero_at_dc(inv);
  const Eigen::Index nu = inv.uncancelled_zeros.size();
  const double bu1 = inv.uncancelled_at_one();
  // B_u(z^{-1}) z^{nu} = χ_u(z^{-1}) as an FIR in z^{-1}: the coefficients of χ_u reversed.
  const Eigen::VectorXd& chi = inv.uncancelled_polynomial;
  const StateSpace tail = fir(chi.reverse() / (bu1 * bu1), plant.time_base());
  return PreviewFilter(balance(series(inv.causal, tail)), inv.relative_degree + static_cast<int>(nu));
}

PreviewFilter zmetc(const StateSpace& plant, double radius) {
  const CancellableInverse inv = cancellable_inverse(plant, radius);
  const Eigen::VectorXcd& zu = inv.uncancelled_zeros;
  for (Eigen::Index i = 0; i < zu.size(); ++i) {
    FFTUNE_CHECK_ARG(std::abs(std::abs(zu(i)) - 1.0) > kOnCircle, "plant",
                     "has a zero on the unit circle (" + describe_zero(zu(i), plant.time_base().sample_time_s()) +
                         "): ZMETC would mirror it onto the circle, a pole that never decays; use zpetc or nmpzitc");
  }
  // 1/(∏(−z_u) ∏(1 − z^{-1}/z_u)) = z^{nu} / (∏(−z_u) ∏(z − 1/z_u)): nu zeros at 0, poles 1/z_u.
  const Zpk mirror(Eigen::VectorXcd::Zero(zu.size()), reciprocals(zu), 1.0 / product_of_negated(zu), plant.time_base());
  return PreviewFilter(balance(series(inv.causal, to_state_space(mirror))), inv.relative_degree);
}

}  // namespace fftune
