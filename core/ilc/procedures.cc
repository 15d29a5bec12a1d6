#include "core/ilc/procedures.h"

#include <cmath>

#include "core/common/error.h"
#include "core/common/format.h"
#include "core/ilc/convergence.h"
#include "core/trajectory/reference.h"

namespace fftune {
namespace {

struct Outcome {
  IlcStatus status;
  std::string reason;
  std::vector<IlcIteration> history;
  Signal last_error;
  Signal learned;
  bool converged;
  double max_error;  // max over axes, last iteration
};

Outcome learn(const AxisModel& axis, Stage& stage, const Reference& reference, const QFilter& q, const LearningSpec& spec) {
  IlcSettings s;
  s.algorithm = IlcAlgorithm::kModelInversion;
  s.gamma = spec.gamma;
  s.q = q;
  s.max_iterations = spec.iterations;
  s.u_limit = spec.u_limit;
  s.divergence_growth = spec.divergence_growth;
  s.convergence_tolerance = 0.0;  // the learner runs on; the convergence is judged here
  IlcLearner learner(axis, reference, s);
  if (spec.convergence_tolerance > 0.0) {
    // Seed 002 sec. IV-B-2: iterate until the error settles, then confirm it stays.
    Signal last_e = Signal::zeros(0, 1, axis.sample_time_s);
    int settled_at = -1;
    double settled_rms = 0.0;
    bool grew = false;
    for (int i = 0; i < spec.iterations && learner.status() == IlcStatus::kWaitingForTrial; ++i) {
      const std::vector<TrialSignals> t = run_ilc(learner, stage, 1);
      last_e = t.back().e;
      const auto& h = learner.history();
      const double rms = h.back().rms.norm();
      if (settled_at < 0) {
        if (h.size() >= 2) {
          const double previous = h[h.size() - 2].rms.norm();
          if (previous > 0.0 && std::abs(rms - previous) < spec.convergence_tolerance * previous) {
            settled_at = static_cast<int>(h.size()) - 1;
            settled_rms = rms;
          }
        }
      } else {
        if (rms > (1.0 + 10.0 * spec.convergence_tolerance) * settled_rms) grew = true;
        if (grew || static_cast<int>(h.size()) - 1 - settled_at >= spec.confirm_iterations) break;
      }
    }
    Outcome o{learner.status(), learner.status_reason(), learner.history(), last_e, learner.learned(), false, 0.0};
    const int confirmed = settled_at < 0 ? 0 : static_cast<int>(o.history.size()) - 1 - settled_at;
    o.converged = learner.status() != IlcStatus::kDiverged && settled_at >= 0 && !grew && confirmed >= spec.confirm_iterations;
    if (learner.status() != IlcStatus::kDiverged) {
      if (grew) {
        o.reason = "the error settled at iteration " + std::to_string(settled_at) + " (RMS " + format_number(settled_rms) +
                   ") and then grew by more than " + format_number(1000.0 * spec.convergence_tolerance) + " %";
      } else if (!o.converged) {
        o.reason = "the RMS error did not settle to " + format_number(100.0 * spec.convergence_tolerance) + " % between iterations within " +
                   std::to_string(spec.iterations) + " iterations (and " + std::to_string(spec.confirm_iterations) + " to confirm)";
      } else {
        o.reason = "settled at iteration " + std::to_string(settled_at) + " and stayed for " + std::to_string(confirmed) + " more";
      }
    }
    o.max_error = o.history.back().max_abs.maxCoeff();
    return o;
  }
  const std::vector<TrialSignals> trials = run_ilc(learner, stage, spec.iterations);
  Outcome o{learner.status(), learner.status_reason(), learner.history(), trials.back().e, learner.learned(), false, 0.0};
  // Convergent: never diverged, and the last error is not growing (at most 1.5× the best of the
  // second half of the iterations).
  o.converged = learner.status() != IlcStatus::kDiverged;
  if (o.converged && o.history.size() >= 4) {
    double best = 1e300;
    for (std::size_t i = o.history.size() / 2; i < o.history.size(); ++i) best = std::min(best, o.history[i].rms.norm());
    if (o.history.back().rms.norm() > 1.5 * best) {
      o.converged = false;
      o.reason = "the error was still growing in the last iterations";
    }
  }
  o.max_error = o.history.back().max_abs.maxCoeff();
  return o;
}

void report(const ProgressFn& progress, double fraction, const std::string& message) {
  if (progress && !progress(fraction, message)) throw Cancelled();
}

}  // namespace


Reference search_excitation(const Reference& reference, SearchExcitation excitation) {
  if (excitation == SearchExcitation::kReference) return reference;
  const Eigen::Index N = reference.length();
  const Eigen::Index at = std::min<Eigen::Index>(N - 1, std::max<Eigen::Index>(50, N / 10));
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(N, reference.channels());
  for (Eigen::Index c = 0; c < reference.channels(); ++c) {
    const Eigen::VectorXd r = reference.position.samples().col(c);
    const double range = r.maxCoeff() - r.minCoeff();
    x.col(c).tail(N - at).setConstant(range > 0.0 ? range : 1.0);
  }
  return reference_from_samples(x, reference.sample_time_s());
}

BandwidthSearchResult q_bandwidth_search(const AxisModel& axis, Stage& stage, const Reference& given, const BandwidthSearchSpec& spec,
                                         const ProgressFn& progress) {
  const Reference reference = search_excitation(given, spec.excitation);
  const double nyquist = 0.5 / axis.sample_time_s;
  const double max_hz = spec.max_hz > 0 ? std::min(spec.max_hz, nyquist) : nyquist;
  FFTUNE_CHECK_ARG(spec.start_hz > 0 && spec.start_hz <= max_hz, "start_hz", "must be in (0, " + format_number(max_hz) + "] Hz");
  FFTUNE_CHECK_ARG(spec.step_hz > 0, "step_hz", "must be > 0");
  FFTUNE_CHECK_ARG(spec.learning.iterations >= 2 && spec.learning.iterations <= 1000, "iterations", "must be 2 … 1000");
  const int total = static_cast<int>(std::floor((max_hz - spec.start_hz) / spec.step_hz)) + 1;
  BandwidthSearchResult result{0.0, 0.0, {}, Signal::zeros(0, 1, axis.sample_time_s), Signal::zeros(0, 1, axis.sample_time_s)};
  result.eq5_first_failure_hz =
      analyze_model_inversion(axis, spec.learning.gamma, QFilter::gaussian(max_hz, spec.learning.support, axis.sample_time_s), 2000).first_failure_hz;
  for (int i = 0; i < total; ++i) {
    const double bw = spec.start_hz + i * spec.step_hz;
    report(progress, static_cast<double>(i) / total, "learning with Q at " + format_number(bw) + " Hz");
    const QFilter q = QFilter::gaussian(bw, spec.learning.support, axis.sample_time_s);
    const Outcome o = learn(axis, stage, reference, q, spec.learning);
    const double eq5 = analyze_model_inversion(axis, spec.learning.gamma, q, 800).max_product;
    result.steps.push_back({bw, o.converged, to_string(o.status), o.reason, o.history, eq5});
    if (!o.converged) break;
    result.max_convergent_hz = bw;
    result.best_error = o.last_error;
    result.best_feedforward = o.learned;
  }
  report(progress, 1.0, "highest convergent bandwidth " + format_number(result.max_convergent_hz) + " Hz");
  return result;
}

LtvTuningResult ltv_q_tuning(const AxisModel& axis, Stage& stage, const Reference& reference, const LtvTuningSpec& spec,
                             const ProgressFn& progress) {
  const double T = axis.sample_time_s;
  const double nyquist = 0.5 / T;
  LtvTuningResult r;
  // Feedback alone.
  {
    const TrialSignals t = stage.run({reference.position, Signal::zeros(0, 1, T), std::nullopt});
    r.feedback_max = t.e.samples().cwiseAbs().colwise().maxCoeff().transpose();
  }
  // Ω*_LTI.
  auto scaled = [&](double from, double to) {
    return [&, from, to](double f, const std::string& m) { return !progress || progress(from + (to - from) * f, m); };
  };
  if (spec.lti_bandwidth_hz) {
    r.lti_bandwidth_hz = *spec.lti_bandwidth_hz;
    FFTUNE_CHECK_ARG(r.lti_bandwidth_hz > 0 && r.lti_bandwidth_hz < nyquist, "lti_bandwidth_hz", "must be in (0, Nyquist)");
  } else {
    r.search = q_bandwidth_search(axis, stage, reference, spec.search, scaled(0.0, 0.4));
    r.lti_bandwidth_hz = r.search->max_convergent_hz;
    FFTUNE_CHECK_ARG(r.lti_bandwidth_hz > 0, "search", "even the lowest Q bandwidth diverged; lower search.start_hz");
  }
  report(progress, 0.4, "learning with the LTI Q at " + format_number(r.lti_bandwidth_hz) + " Hz");
  const Outcome lti = learn(axis, stage, reference, QFilter::gaussian(r.lti_bandwidth_hz, spec.learning.support, T), spec.learning);
  r.lti_error = lti.last_error;
  r.lti_max = lti.history.back().max_abs;
  // α-segments from the Wigner–Ville distribution of the converged LTI error.
  SegmentDetection rule = spec.detection;
  rule.lti_bandwidth_hz = r.lti_bandwidth_hz;
  r.alpha_segments = detect_alpha_segments(lti.last_error, spec.wigner_window, rule);
  r.profile = {r.lti_bandwidth_hz, {}, spec.smoothing_samples};
  r.profile_hz = Eigen::VectorXd::Constant(reference.length(), r.lti_bandwidth_hz);
  r.ltv_max = r.lti_max;
  r.ltv_error = lti.last_error;
  r.ltv_feedforward = lti.learned;
  if (r.alpha_segments.empty()) {
    report(progress, 1.0, "no α-segments above the LTI bandwidth: the LTI Q is kept");
    return r;
  }
  double best = lti.max_error;
  const std::size_t total = spec.beta_fractions.size() * spec.alpha_factors.size() * spec.alpha_widths.size();
  std::size_t done = 0;
  bool improved_with_previous_beta = true;
  for (double beta_fraction : spec.beta_fractions) {
    if (!improved_with_previous_beta) break;  // lowering Ω_β further stopped helping
    improved_with_previous_beta = false;
    const double beta = beta_fraction * r.lti_bandwidth_hz;
    for (double factor : spec.alpha_factors) {
      const double alpha = std::min(factor * r.lti_bandwidth_hz, 0.95 * nyquist);
      for (int width : spec.alpha_widths) {
        report(progress, 0.45 + 0.55 * static_cast<double>(done++) / static_cast<double>(total),
               "Ω_β " + format_number(beta) + " Hz, Ω_α " + format_number(alpha) + " Hz, N_α " + std::to_string(width));
        BandwidthProfileSpec p{beta, {}, spec.smoothing_samples};
        for (const DetectedSegment& s : r.alpha_segments) p.segments.push_back({s.time_s, alpha, width});
        const Eigen::VectorXd omega = bandwidth_profile(p, reference.length(), T);
        const Outcome o = learn(axis, stage, reference, QFilter::gaussian_ltv(omega, spec.learning.support, T), spec.learning);
        r.candidates.push_back({beta, alpha, width, o.converged, o.max_error});
        if (o.converged && o.max_error < best) {
          best = o.max_error;
          improved_with_previous_beta = true;
          r.profile = p;
          r.profile_hz = omega;
          r.ltv_max = o.history.back().max_abs;
          r.ltv_error = o.last_error;
          r.ltv_feedforward = o.learned;
        }
      }
    }
  }
  report(progress, 1.0, "tuned: max error " + format_number(best));
  return r;
}

}  // namespace fftune
