#include "core/ilc/learner.h"

#include <cmath>
#include <functional>
#include <numbers>

#include "core/common/error.h"
#include "core/common/format.h"
#include "core/inversion/approximate_inverse.h"
#include "core/lti/interconnect.h"
#include "core/metrics/metrics.h"

namespace fftune {

std::string to_string(IlcAlgorithm a) {
  switch (a) {
    case IlcAlgorithm::kModelInversion: return "model_inversion";
    case IlcAlgorithm::kTcInversion: return "tc_inversion";
    case IlcAlgorithm::kNoilc: return "noilc";
  }
  return "?";
}

std::string to_string(IlcStatus s) {
  switch (s) {
    case IlcStatus::kWaitingForTrial: return "waiting_for_trial";
    case IlcStatus::kConverged: return "converged";
    case IlcStatus::kDiverged: return "diverged";
    case IlcStatus::kStopped: return "stopped";
  }
  return "?";
}

namespace {

/// Learning needs a stable closed loop: every process it inverts or optimizes over is one of
/// the loop's closed-loop maps. Said as a control engineer says it, with the worst pole.
void require_stable_loop(const AxisModel& axis) {
  const Eigen::VectorXcd poles = feedback(axis.plant, axis.feedback).poles();
  Eigen::Index worst = 0;
  for (Eigen::Index i = 1; i < poles.size(); ++i)
    if (std::abs(poles(i)) > std::abs(poles(worst))) worst = i;
  if (poles.size() == 0 || std::abs(poles(worst)) < 1.0) return;
  const std::complex<double> p = poles(worst);
  const std::string where = std::abs(p.imag()) < 1e-12 * std::abs(p)
                                ? "z = " + format_number(p.real())
                                : "z = " + format_number(p.real()) + " ± " + format_number(std::abs(p.imag())) + "j (" +
                                      format_number(std::abs(std::arg(p)) / (2.0 * std::numbers::pi * axis.sample_time_s)) + " Hz)";
  throw InvalidArgument("plant", "the closed loop has a pole at " + where + ", |z| = " + format_number(std::abs(p)) +
                                     " >= 1: the loop is unstable and no learning converges on it; fix the feedback first");
}

/// max over the frequencies up to Nyquist of |Q| |1 − γ F T_c|: the contraction of the T_c
/// update (seed 002 eq. 5 with L = γ F K and P = S G, so I − L P = 1 − γ F T_c). An LTV Q
/// counts as 1 (its frozen responses all lie below).
struct Contraction {
  double value = 0.0;
  double frequency_hz = 0.0;
};

Contraction tc_contraction(const PreviewFilter& F, const StateSpace& tc, const QFilter& q, double gamma) {
  constexpr int kPoints = 2048;
  const double nyquist = tc.time_base().nyquist_hz();
  Eigen::VectorXd f(kPoints);
  for (int i = 0; i < kPoints; ++i) f(i) = nyquist * (i + 1) / kPoints;
  const Eigen::VectorXcd Fr = F.frequency_response(f), Tr = tc.frequency_response_siso(f);
  const Eigen::VectorXd Qr = q.kind() == "none" || q.is_time_varying() ? Eigen::VectorXd::Ones(kPoints) : q.frequency_response(f);
  Contraction worst;
  for (int i = 0; i < kPoints; ++i) {
    const double c = std::abs(Qr(i)) * std::abs(1.0 - gamma * Fr(i) * Tr(i));
    if (!(c <= worst.value)) worst = {c, f(i)};
  }
  return worst;
}

/// The nominal process from the feedforward input to the error (seed 002 eq. 1):
/// P = S G (parallel) or T (serial). The error is e = S r − P w.
StateSpace nominal_process(const AxisModel& axis) {
  const LoopSystems loops = loop_systems(axis.plant, axis.feedback);
  return axis.structure == FeedforwardStructure::kParallel ? loops.process_sensitivity : loops.complementary;
}

}  // namespace

IlcLearner::IlcLearner(const AxisModel& axis, const Reference& reference, IlcSettings settings, Signal base)
    : axis_(axis), reference_(reference), settings_(std::move(settings)), base_(std::move(base)), learned_(Signal::zeros(0, 1, 1.0)) {
  const double T = axis.sample_time_s;
  require_sample_time(reference.position, T, "reference");
  FFTUNE_CHECK_ARG(reference.channels() <= axis.plant.outputs(), "reference",
                   "has " + std::to_string(reference.channels()) + " channels for an axis of " + std::to_string(axis.plant.outputs()) + " outputs");
  FFTUNE_CHECK_ARG(std::isfinite(settings_.gamma) && settings_.gamma > 0.0 && settings_.gamma <= 1.0, "gamma",
                   "must be in (0, 1], got " + format_number(settings_.gamma));
  FFTUNE_CHECK_ARG(settings_.max_iterations >= 1 && settings_.max_iterations <= 10000, "max_iterations", "must be 1 … 10000");
  FFTUNE_CHECK_ARG(settings_.u_limit > 0.0, "u_limit", "must be > 0");
  FFTUNE_CHECK_ARG(settings_.divergence_growth > 1.0, "divergence_growth", "must be > 1");
  const Eigen::Index N = reference.length();
  if (settings_.q.kind() != "none") {
    FFTUNE_CHECK_ARG(std::abs(settings_.q.sample_time_s() - T) <= 1e-12 * T, "q", "sample time differs from the axis");
    FFTUNE_CHECK_ARG(2 * settings_.q.support() + 1 <= N, "q.support",
                     "the Q support (" + std::to_string(settings_.q.support()) + " samples each side) is longer than the trial (" +
                         std::to_string(N) + " samples)");
  }
  const int channels = axis.structure == FeedforwardStructure::kParallel ? axis.plant.inputs() : axis.plant.outputs();
  learned_ = Signal::zeros(N, channels, T);
  if (base_.length() == 0) base_ = Signal::zeros(N, channels, T);
  FFTUNE_CHECK_ARG(base_.length() == N && base_.channels() == channels, "base_feedforward",
                   "must have " + std::to_string(N) + " samples and " + std::to_string(channels) + " channels");
  require_stable_loop(axis);
  const StateSpace process = nominal_process(axis);
  try {
    switch (settings_.algorithm) {
      case IlcAlgorithm::kModelInversion:
        inverse_ = stable_inverse(process);
        break;
      case IlcAlgorithm::kTcInversion: {
        FFTUNE_CHECK_ARG(axis.plant.is_siso(), "algorithm", "tc_inversion (seed 000) is SISO; use model_inversion for MIMO axes");
        FFTUNE_CHECK_ARG(axis.structure == FeedforwardStructure::kParallel, "algorithm", "tc_inversion needs the parallel structure");
        // In state space (inversion/approximate_inverse.h): T_c's factored form is for display.
        const StateSpace tc = loop_systems(axis.plant, axis.feedback).complementary;
        try {
          const char* asked = settings_.tc_inverse == TcInverse::kZpetc ? "ZPETC" : "NMPZITC";
          tc_inverse_ = settings_.tc_inverse == TcInverse::kZpetc ? zpetc(tc) : nmpzitc(tc);
          const Contraction c = tc_contraction(*tc_inverse_, tc, settings_.q, settings_.gamma);
          if (c.value > 1.0 + 1e-9) {
            // T_c^{-1} u_fb = T_c^{-1} K e = (S G)^{-1} e: the same update through the stable inverse
            // of S G, whose zeros are the plant's — the controller's zeros (a Tustin controller's at
            // z = −1, a notch's) cancel in it, so nothing needs to be left uncancelled.
            tc_inverse_.reset();
            inverse_ = stable_inverse(loop_systems(axis.plant, axis.feedback).process_sensitivity);
            notes_.push_back(std::string("T_c inverse: ") + asked + " would not converge (|Q| |1 - gamma F T_c| reaches " +
                             format_number(c.value) + " at " + format_number(c.frequency_hz) +
                             " Hz, where T_c's zeros on or near the unit circle are left uncancelled); the update T_c^-1 u_fb = (S G)^-1 e is "
                             "computed through the stable inverse of S G instead, in which the controller's zeros cancel");
          }
        } catch (const InvalidArgument& e) {
          if (e.field() != "plant") throw;
          throw InvalidArgument("plant", "T_c (the complementary sensitivity) " + e.reason());
        }
        break;
      }
      case IlcAlgorithm::kNoilc:
        process_ = process;
        break;
    }
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(e.field() == "plant" || e.field() == "algorithm" ? e.field() : "plant", e.reason());
  }
  for (const std::string& n : notes_) reason_ += (reason_.empty() ? "" : "; ") + n;
}

Signal IlcLearner::feedforward() const { return Signal(base_.samples() + learned_.samples(), learned_.sample_time_s()); }

Signal IlcLearner::learning_step(const TrialSignals& trial) const {
  const double g = settings_.gamma;
  switch (settings_.algorithm) {
    case IlcAlgorithm::kModelInversion: {
      const Signal correction = apply_stable_inverse(*inverse_, trial.e);
      return settings_.q.apply(Signal(learned_.samples() + g * correction.samples(), learned_.sample_time_s()));
    }
    case IlcAlgorithm::kTcInversion: {
      // u_fb is held beyond the trial: it ends at rest, where it holds a static-gain plant's force.
      const Signal correction = tc_inverse_ ? tc_inverse_->apply(trial.u_fb, SignalExtension::kHoldLast)
                                            : apply_stable_inverse(*inverse_, trial.e);
      return settings_.q.apply(Signal(learned_.samples() + g * correction.samples(), learned_.sample_time_s()));
    }
    case IlcAlgorithm::kNoilc: {
      // The optimization acts on the total feedforward; the base part is given.
      const Signal total = feedforward();
      const Signal next = noilc_update(*process_, total, trial.e, settings_.noilc);
      Eigen::MatrixXd step = learned_.samples() + g * (next.samples() - total.samples());
      return settings_.q.apply(Signal(std::move(step), learned_.sample_time_s()));
    }
  }
  return learned_;
}

IlcStatus IlcLearner::submit(const TrialSignals& trial) {
  FFTUNE_CHECK_ARG(status_ == IlcStatus::kWaitingForTrial, "trial",
                   "the session is " + to_string(status_) + ", not waiting for a trial");
  const Eigen::Index N = learned_.length();
  require_sample_time(trial.e, learned_.sample_time_s(), "trial");
  FFTUNE_CHECK_ARG(trial.e.length() == N, "trial",
                   "has " + std::to_string(trial.e.length()) + " samples but the session's reference has " + std::to_string(N));
  FFTUNE_CHECK_ARG(trial.e.channels() == axis_.plant.outputs(), "trial",
                   "error has " + std::to_string(trial.e.channels()) + " channels, the axis " + std::to_string(axis_.plant.outputs()) + " outputs");
  if (settings_.algorithm == IlcAlgorithm::kTcInversion) {
    FFTUNE_CHECK_ARG(trial.u_fb.length() == N && trial.u_fb.channels() == axis_.plant.inputs(), "trial",
                     "tc_inversion needs the feedback control signal u_fb of the trial");
  }
  const ErrorMetrics m = error_metrics(trial.e);
  const double applied_max = feedforward().samples().cwiseAbs().maxCoeff();
  history_.push_back({static_cast<int>(history_.size()), m.rms, m.max_abs, applied_max});
  const double rms = m.rms.norm();
  const bool first = history_.size() == 1;
  if (first || rms < best_rms_) best_rms_ = rms;
  if (!std::isfinite(rms)) {
    status_ = IlcStatus::kDiverged;
    reason_ = "the error is not finite";
    return status_;
  }
  if (!first && rms > settings_.divergence_growth * best_rms_) {
    status_ = IlcStatus::kDiverged;
    reason_ = "the error grew to " + format_number(rms / best_rms_) + " x its best value (limit " +
              format_number(settings_.divergence_growth) + ")";
    return status_;
  }
  Signal next = learning_step(trial);
  const double next_max = next.samples().cwiseAbs().maxCoeff() + base_.samples().cwiseAbs().maxCoeff();
  if (!std::isfinite(next_max) || (base_.samples() + next.samples()).cwiseAbs().maxCoeff() > settings_.u_limit) {
    status_ = IlcStatus::kDiverged;
    reason_ = "the next feedforward would reach " + format_number(next_max) + " > u_limit " + format_number(settings_.u_limit) +
              "; it was not handed out";
    return status_;
  }
  learned_ = std::move(next);
  if (!first) {
    const double previous = history_[history_.size() - 2].rms.norm();
    if (previous > 0 && std::abs(rms - previous) / previous < settings_.convergence_tolerance) {
      status_ = IlcStatus::kConverged;
      reason_ = "rms changed by less than " + format_number(100 * settings_.convergence_tolerance) + " % between iterations";
      return status_;
    }
  }
  if (static_cast<int>(history_.size()) >= settings_.max_iterations) {
    status_ = IlcStatus::kStopped;
    reason_ = "reached max_iterations = " + std::to_string(settings_.max_iterations);
  }
  return status_;
}

void IlcLearner::restore(Signal learned, std::vector<IlcIteration> history, IlcStatus status, std::string reason) {
  FFTUNE_CHECK_ARG(learned.length() == learned_.length() && learned.channels() == learned_.channels(), "learned",
                   "shape differs from the session's (" + std::to_string(learned_.length()) + " x " + std::to_string(learned_.channels()) + ")");
  learned_ = std::move(learned);
  history_ = std::move(history);
  status_ = status;
  reason_ = std::move(reason);
  // A session stored before its first trial has no reason yet: it keeps the learner's notes.
  if (reason_.empty() && status_ == IlcStatus::kWaitingForTrial)
    for (const std::string& n : notes_) reason_ += (reason_.empty() ? "" : "; ") + n;
  best_rms_ = 0.0;
  for (std::size_t i = 0; i < history_.size(); ++i) {
    const double r = history_[i].rms.norm();
    if (i == 0 || r < best_rms_) best_rms_ = r;
  }
}

void IlcLearner::stop(std::string reason) {
  status_ = IlcStatus::kStopped;
  reason_ = std::move(reason);
}

std::vector<TrialSignals> run_ilc(IlcLearner& learner, Stage& stage, int iterations, const std::function<bool(int, int)>& progress) {
  std::vector<TrialSignals> trials;
  for (int i = 0; i < iterations && learner.status() == IlcStatus::kWaitingForTrial; ++i) {
    // The reference is the learner's; the stage pads missing channels.
    trials.push_back(stage.run({learner.reference().position, learner.feedforward(), std::nullopt}));
    learner.submit(trials.back());
    if (progress && !progress(i + 1, iterations)) {
      if (learner.status() == IlcStatus::kWaitingForTrial) learner.stop("cancelled");
      break;
    }
  }
  return trials;
}

}  // namespace fftune
