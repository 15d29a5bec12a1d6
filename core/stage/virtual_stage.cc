#include "core/stage/virtual_stage.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "core/common/checks.h"
#include "core/common/error.h"
#include "core/common/format.h"

namespace fftune {

Eigen::MatrixXd seeded_normal(Eigen::Index rows, Eigen::Index cols, std::uint64_t seed) {
  std::mt19937_64 engine(seed);
  auto uniform = [&engine]() {
    // 53 random bits in (0, 1].
    return (static_cast<double>(engine() >> 11) + 1.0) * (1.0 / 9007199254740992.0);
  };
  Eigen::MatrixXd out(rows, cols);
  const Eigen::Index total = rows * cols;
  double* data = out.data();
  for (Eigen::Index i = 0; i < total; i += 2) {
    const double radius = std::sqrt(-2.0 * std::log(uniform()));
    const double angle = 2.0 * std::numbers::pi * uniform();
    data[i] = radius * std::cos(angle);
    if (i + 1 < total) data[i + 1] = radius * std::sin(angle);
  }
  return out;
}

VirtualStage::VirtualStage(VirtualStageConfig config) : config_(std::move(config)) {
  const StateSpace& P = config_.plant;
  const StateSpace& K = config_.controller;
  FFTUNE_CHECK_ARG(P.time_base().is_discrete(), "plant", "the virtual stage needs a discrete-time plant");
  require_same_time_base(P.time_base(), K.time_base(), "controller");
  FFTUNE_CHECK_ARG(K.inputs() == P.outputs() && K.outputs() == P.inputs(), "controller",
                   "is " + format_shape(K.outputs(), K.inputs()) + " but the plant needs " +
                       format_shape(P.inputs(), P.outputs()) + " (inputs x outputs)");
  if (config_.noise_std.size() == 0) config_.noise_std = Eigen::VectorXd::Zero(P.outputs());
  FFTUNE_CHECK_ARG(config_.noise_std.size() == P.outputs(), "noise_std",
                   "needs one value per output (" + std::to_string(P.outputs()) + "), got " +
                       std::to_string(config_.noise_std.size()));
  for (Eigen::Index i = 0; i < config_.noise_std.size(); ++i) {
    FFTUNE_CHECK_ARG(std::isfinite(config_.noise_std(i)) && config_.noise_std(i) >= 0.0, "noise_std",
                     "must be finite and >= 0, got " + format_number(config_.noise_std(i)));
  }
  if (config_.disturbance) {
    const auto& d = *config_.disturbance;
    if (d.cogging_amplitude.size() > 0) {
      FFTUNE_CHECK_ARG(d.cogging_amplitude.size() == P.inputs(), "disturbance.cogging_amplitude",
                       "needs one value per input (" + std::to_string(P.inputs()) + ")");
      require_finite(d.cogging_amplitude, "disturbance.cogging_amplitude");
      require_positive(d.cogging_pitch_m, "disturbance.cogging_pitch_m");
    }
    if (d.input_profile) {
      FFTUNE_CHECK_ARG(d.input_profile->channels() == P.inputs(), "disturbance.input_profile",
                       "needs one channel per input (" + std::to_string(P.inputs()) + ")");
      require_sample_time(*d.input_profile, sample_time_s(), "disturbance.input_profile");
    }
  }
  if (config_.input_range) {
    const InputRange& range = *config_.input_range;
    FFTUNE_CHECK_ARG(range.min.size() == P.inputs() && range.max.size() == P.inputs(), "input_range",
                     "needs min and max per input (" + std::to_string(P.inputs()) + ")");
    for (Eigen::Index i = 0; i < range.min.size(); ++i) {
      FFTUNE_CHECK_ARG(std::isfinite(range.min(i)) && std::isfinite(range.max(i)) && range.min(i) < 0.0 && range.max(i) > 0.0,
                       "input_range", "needs min < 0 < max (about the operating point), got [" + format_number(range.min(i)) + ", " +
                                          format_number(range.max(i)) + "] for input " + std::to_string(i));
    }
  }
  const Eigen::MatrixXd loop = Eigen::MatrixXd::Identity(P.inputs(), P.inputs()) + K.D() * P.D();
  Eigen::FullPivLU<Eigen::MatrixXd> lu(loop);
  FFTUNE_CHECK_ARG(lu.isInvertible() && lu.rcond() > 1e-12, "controller",
                   "the loop is algebraically ill-posed: I + D_controller D_plant is singular");
}

TrialSignals VirtualStage::run(const TrialInput& input) {
  const StateSpace& P = config_.plant;
  const StateSpace& K = config_.controller;
  const double T = sample_time_s();
  const int m = P.inputs();
  const int p = P.outputs();
  require_sample_time(input.reference, T, "reference");
  FFTUNE_CHECK_ARG(input.reference.channels() <= p, "reference",
                   "has " + std::to_string(input.reference.channels()) + " channels but the axis has " +
                       std::to_string(p) + " outputs");
  const Eigen::Index N = input.reference.length();
  FFTUNE_CHECK_ARG(N > 0, "reference", "is empty");
  const int ff_channels = config_.structure == FeedforwardStructure::kParallel ? m : p;
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(N, ff_channels);
  if (input.feedforward.length() > 0) {
    require_sample_time(input.feedforward, T, "feedforward");
    FFTUNE_CHECK_ARG(input.feedforward.length() == N, "feedforward",
                     "has " + std::to_string(input.feedforward.length()) + " samples but the reference has " +
                         std::to_string(N));
    FFTUNE_CHECK_ARG(input.feedforward.channels() == ff_channels, "feedforward",
                     "has " + std::to_string(input.feedforward.channels()) + " channels, expected " +
                         std::to_string(ff_channels) +
                         (config_.structure == FeedforwardStructure::kParallel ? " (plant inputs, parallel)"
                                                                               : " (outputs, serial)"));
    w = input.feedforward.samples();
  }
  Eigen::MatrixXd r = Eigen::MatrixXd::Zero(N, p);
  r.leftCols(input.reference.channels()) = input.reference.samples();

  const std::uint64_t seed = input.noise_seed.value_or(config_.seed + trials_run_);
  ++trials_run_;
  Eigen::MatrixXd noise = Eigen::MatrixXd::Zero(N, p);
  if (config_.noise_std.cwiseAbs().maxCoeff() > 0.0) {
    noise = seeded_normal(N, p, seed);
    for (int i = 0; i < p; ++i) noise.col(i) *= config_.noise_std(i);
  }

  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(N, m);
  const RepeatableDisturbance* dist = config_.disturbance ? &*config_.disturbance : nullptr;
  if (dist && dist->input_profile) {
    const Eigen::Index len = std::min(N, dist->input_profile->length());
    d.topRows(len) = dist->input_profile->samples().topRows(len);
  }
  const bool cogging = dist && dist->cogging_amplitude.size() > 0;

  const Eigen::MatrixXd loop_inv =
      (Eigen::MatrixXd::Identity(m, m) + K.D() * P.D()).fullPivLu().inverse();  // (I + D_K D_P)^{-1}
  Eigen::VectorXd xp = Eigen::VectorXd::Zero(P.states());
  Eigen::VectorXd xc = Eigen::VectorXd::Zero(K.states());
  Eigen::MatrixXd Y(N, p), E(N, p), Ufb(N, m);
  Eigen::VectorXd u(m), ufb(m), e_ctrl(p), y(p), dk(m), y_free(p), command(m);
  const InputRange* range = config_.input_range ? &*config_.input_range : nullptr;
  Eigen::VectorXi clipped = Eigen::VectorXi::Zero(m);
  Eigen::VectorXd peak = Eigen::VectorXd::Zero(m);
  for (Eigen::Index k = 0; k < N; ++k) {
    y_free = P.C() * xp;  // plant output without this sample's input
    dk = d.row(k).transpose();
    if (cogging) {
      for (int i = 0; i < m; ++i) {
        const double position = y_free(std::min(i, p - 1));
        dk(i) += dist->cogging_amplitude(i) * std::sin(2.0 * std::numbers::pi * position / dist->cogging_pitch_m);
      }
    }
    // Controller input c = r (+ w if serial) − (y_free + D_p u + n), u = sat(u_fb + (w if parallel)) + d.
    Eigen::VectorXd u_extra = dk;
    Eigen::VectorXd c_base = r.row(k).transpose() - noise.row(k).transpose() - y_free;
    if (config_.structure == FeedforwardStructure::kParallel) {
      u_extra += w.row(k).transpose();
    } else {
      c_base += w.row(k).transpose();
    }
    // u_fb = C_K x_c + D_K (c_base − D_p (u_fb + u_extra))
    ufb = loop_inv * (K.C() * xc + K.D() * (c_base - P.D() * u_extra));
    u = ufb + u_extra;
    if (range) {
      command = u - dk;  // what the amplifier is asked for
      for (int i = 0; i < m; ++i) {
        peak(i) = std::max(peak(i), std::abs(command(i)));
        const double applied = std::clamp(command(i), range->min(i), range->max(i));
        if (applied != command(i)) ++clipped(i);
        u(i) = applied + dk(i);
      }
    }
    y = y_free + P.D() * u;
    e_ctrl = c_base - P.D() * u;
    Y.row(k) = (y + noise.row(k).transpose()).transpose();
    E.row(k) = r.row(k) - Y.row(k);
    Ufb.row(k) = ufb.transpose();
    xp = P.A() * xp + P.B() * u;
    xc = K.A() * xc + K.B() * e_ctrl;
  }
  TrialSignals out{Signal(r, T), Signal(Y, T), Signal(E, T), Signal(w, T), Signal(Ufb, T)};
  if (range) {
    out.saturated_samples = clipped;
    out.command_peak = peak;
  }
  return out;
}

}  // namespace fftune
