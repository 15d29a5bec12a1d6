#include "core/ff/procedures.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "core/common/checks.h"
#include "core/common/error.h"
#include "core/common/format.h"
#include "core/ilc/noilc.h"
#include "core/ilc/rest_needs.h"
#include "core/inversion/approximate_inverse.h"
#include "core/lti/polynomial.h"
#include "core/lti/interconnect.h"
#include "core/metrics/metrics.h"
#include "core/signal/filter.h"

namespace fftune {

namespace {

void report(const ProgressFn& progress, double fraction, const std::string& message) {
  if (progress && !progress(std::clamp(fraction, 0.0, 1.0), message)) throw Cancelled();
}

std::pair<double, double> rms_max(const Signal& e) {
  const ErrorMetrics m = error_metrics(e);
  return {m.rms(0), m.max_abs(0)};
}

void require_siso(const Stage& stage, const std::string& field) {
  FFTUNE_CHECK_ARG(stage.inputs() == 1 && stage.outputs() == 1, field,
                   "feedforward controllers are SISO; the stage has " + std::to_string(stage.inputs()) + " inputs and " +
                       std::to_string(stage.outputs()) + " outputs");
}

}  // namespace

TrialSignals run_controller(const FeedforwardController& controller, Stage& stage, const Reference& reference,
                            std::optional<std::uint64_t> noise_seed) {
  require_siso(stage, "reference");
  return stage.run({reference.position, controller.feedforward(reference), noise_seed});
}

// ---------------------------------------------------------------------------------------------

PipelineSpec::PipelineSpec() {
  ilc.algorithm = IlcAlgorithm::kTcInversion;
  ilc.max_iterations = 8;
  ilc.convergence_tolerance = 1e-4;
  search.pole_margin = kDeltaFPoleMargin;
}

namespace {

double largest_pole_radius(const DeltaFModel& m) {
  if (m.a.size() <= 1) return 0.0;
  return poly_roots(m.a).cwiseAbs().maxCoeff();
}

/// ΔF(1) / the basis coefficient of ΔF's input derivative.
double dc_gain_relative_to_basis(const DeltaFModel& m, const BasisSpec& basis, const Eigen::VectorXd& coefficients) {
  const BasisTerm input = m.input == DeltaFInput::kSnap ? BasisTerm::kSnap : BasisTerm::kAcceleration;
  for (std::size_t i = 0; i < basis.terms.size(); ++i) {
    if (basis.terms[i] != input) continue;
    const double c = coefficients(static_cast<Eigen::Index>(i));
    return c != 0.0 ? (m.b.sum() / m.a.sum()) / c : std::numeric_limits<double>::quiet_NaN();
  }
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

PipelinePadding pipeline_padding(const RestNeeds& loop, const Reference& reference, double sample_time_s, int d_max) {
  const RestNeeds n = rest_needs(loop, reference);
  PipelinePadding p;
  p.lead_in_needed = n.lead_in_needed;
  p.dwell_needed = n.dwell_needed;
  p.lead_in = n.lead_in_missing();
  p.dwell = n.dwell_missing();
  if (p.lead_in > 0 || p.dwell > 0) {
    p.reason = n.describe(sample_time_s) + ", ΔF's shift up to " + std::to_string(std::max(d_max, 0)) + " included: " +
               std::to_string(p.lead_in) + " and " + std::to_string(p.dwell) + " samples at rest were added, and every stage ran on the padded references";
  }
  return p;
}

PipelineResult run_pipeline(const AxisModel& axis, Stage& stage, const Reference& given_training, const std::vector<Reference>& given_others,
                            const PipelineSpec& spec, const ProgressFn& progress) {
  require_siso(stage, "axis");
  validate(spec.basis, "basis");
  FFTUNE_CHECK_ARG(spec.basis.alignment == BasisAlignment::kPlanned, "basis", "seed 000 fits the planned derivatives");
  const double T = axis.sample_time_s;
  require_sample_time(given_training.position, T, "reference");
  for (const Reference& r : given_others) require_sample_time(r.position, T, "references");
  validate(spec.search, given_training.length());
  PipelineResult out;
  // A reference that starts or ends moving gets the rest the loop needs (issue 18 item 4).
  // The loop's needs once; each reference gets what it lacks of them.
  const std::optional<RestNeeds> loop =
      spec.pad_references ? std::optional<RestNeeds>(loop_rest_needs(axis, spec.search.d_max)) : std::nullopt;
  if (loop) out.padding = pipeline_padding(*loop, given_training, T, spec.search.d_max);
  const Reference training = padded_reference(given_training, out.padding.lead_in, out.padding.dwell);
  out.training = training;
  std::vector<Reference> others;
  for (const Reference& r : given_others) {
    const PipelinePadding p = loop ? pipeline_padding(*loop, r, T, spec.search.d_max) : PipelinePadding{};
    others.push_back(padded_reference(r, p.lead_in, p.dwell));
  }
  const int n_ilc = spec.ilc.max_iterations;
  const double total = 2.0 * n_ilc + 4.0 + static_cast<double>(others.size());
  double done = 0.0;

  // 1. Learn the ILC signal on the training reference (seed 000 sec. III).
  IlcLearner learner(axis, training, spec.ilc);
  run_ilc(learner, stage, n_ilc, [&](int i, int) {
    report(progress, (done + i) / total, "ILC iteration " + std::to_string(i));
    return true;
  });
  done += n_ilc;
  out.ilc_history = learner.history();
  out.ilc_signal = learner.learned();

  // 2. Fit the basis (eq. 13–15).
  std::vector<std::string> names;
  for (BasisTerm t : spec.basis.terms) names.push_back(to_string(t));
  out.basis_fit = least_squares(basis_regressor(training, spec.basis, 0), out.ilc_signal.channel(0), names, "reference");
  out.basis = FeedforwardController::basis(spec.basis, out.basis_fit.coefficients, T);
  report(progress, ++done / total, "basis fitted");

  // 3. Learn the residual with the basis feedforward applied underneath (sec. V-B).
  const Signal base = out.basis->feedforward(training);
  IlcLearner residual(axis, training, spec.ilc, base);
  run_ilc(residual, stage, n_ilc, [&](int i, int) {
    report(progress, (done + i) / total, "residual ILC iteration " + std::to_string(i));
    return true;
  });
  done += n_ilc;
  out.residual_history = residual.history();
  out.residual_signal = residual.learned();

  // 4. ΔF search on the residual (sec. V-B, VII).
  const Signal& input = training.derivative(spec.deltaf_input == DeltaFInput::kSnap ? 4 : 2);
  out.search = search_deltaf(out.residual_signal, input, spec.deltaf_input, spec.search);
  out.first_flat = first_flat_d(out.search, spec.flat_tolerance);
  // A ranked candidate's model: the search's own for its best (stabilized if it was), refitted
  // for another (a stabilized one other than the best is not rebuilt: unset).
  const auto model_of = [&](const DeltaFCandidate& c) -> std::optional<DeltaFModel> {
    if (c.d == out.search.best.d && c.m == out.search.best.m && c.n == out.search.best.n) return out.search.best_model;
    if (c.stabilized) return std::nullopt;
    return fit_deltaf(out.residual_signal, input, spec.deltaf_input, c.d, c.m, c.n);
  };
  std::optional<DeltaFModel> selected_model;
  if (out.search.found) {
    out.selected = spec.deltaf_selection == DeltaFSelection::kFirstFlat && out.first_flat ? *out.first_flat : out.search.best;
    selected_model = model_of(*out.selected);
    if (selected_model) out.basis_deltaf = FeedforwardController::basis_deltaf(spec.basis, out.basis_fit.coefficients, *selected_model);
  }
  std::optional<FeedforwardController> deltaf_d0;
  for (const DeltaFCandidate& c : out.search.best_per_d)
    if (c.d == 0 && c.ranked()) out.best_d0 = c;
  if (out.best_d0) {
    if (const auto m = model_of(*out.best_d0)) deltaf_d0 = FeedforwardController::basis_deltaf(spec.basis, out.basis_fit.coefficients, *m);
  }
  report(progress, ++done / total, "ΔF search done");

  // 5. Evaluate on the training reference and the others.
  auto evaluate = [&](const std::string& name, int index, const Signal& u_ff, const Reference& r) {
    const TrialSignals t = stage.run({r.position, u_ff, std::nullopt});
    const auto [rms, mx] = rms_max(t.e);
    out.stages.push_back({name, index, rms, mx, t.e});
  };
  // 6. ΔF joins the recommended controller only where it is better than the basis alone.
  DeltaFDecision& decision = out.deltaf_decision;
  decision.pole_margin = spec.search.pole_margin;
  decision.pole_radius = std::numeric_limits<double>::quiet_NaN();
  decision.dc_gain_relative_to_basis = std::numeric_limits<double>::quiet_NaN();
  std::string worse, basis_worse;
  const auto where = [](int index) { return index == 0 ? std::string("the training reference") : "evaluation reference " + std::to_string(index); };
  for (int index = 0; index <= static_cast<int>(others.size()); ++index) {
    const Reference& r = index == 0 ? training : others[static_cast<std::size_t>(index - 1)];
    evaluate("no_feedforward", index, Signal::zeros(r.length(), 1, T), r);
    const double none = out.stages.back().rms;
    const Signal basis_u = out.basis->feedforward(r);
    evaluate("basis", index, basis_u, r);
    const double without = out.stages.back().rms;
    if (!(without < none) && basis_worse.empty()) {
      basis_worse = "the basis is not better than no feedforward on " + where(index) + " (RMS " + format_number(without) + " against " +
                    format_number(none) + ")";
    }
    // The residual ILC signal of the training reference, applied as it is (cut or zero-padded).
    Eigen::MatrixXd learned = Eigen::MatrixXd::Zero(r.length(), 1);
    const Eigen::Index common = std::min(r.length(), out.residual_signal.length());
    learned.topRows(common) = out.residual_signal.samples().topRows(common);
    evaluate(index == 0 ? "basis+ilc" : "basis+training_ilc", index, Signal(basis_u.samples() + learned, T), r);
    if (out.basis_deltaf) {
      evaluate("basis+deltaf", index, out.basis_deltaf->feedforward(r), r);
      const double with = out.stages.back().rms;
      if (!(with < without) && worse.empty()) {
        worse = "basis + ΔF is not better than basis alone on " + where(index) + " (RMS " + format_number(with) + " against " +
                format_number(without) + ")";
      }
    }
    if (deltaf_d0) evaluate("basis+deltaf_d0", index, deltaf_d0->feedforward(r), r);
    report(progress, ++done / total,
           index == 0 ? std::string("evaluated on the training reference")
                      : "evaluated on other reference " + std::to_string(index) + " of " + std::to_string(others.size()));
  }
  if (!out.basis_deltaf) {
    decision.reason = "no ΔF candidate with every pole within |z| <= 1 - " + format_number(decision.pole_margin) + " was found";
  } else {
    decision.pole_radius = largest_pole_radius(*selected_model);
    decision.dc_gain_relative_to_basis = dc_gain_relative_to_basis(*selected_model, spec.basis, out.basis_fit.coefficients);
    decision.accepted = worse.empty();
    decision.reason = decision.accepted ? "basis + ΔF has a lower RMS error than basis alone on the training reference" +
                                              std::string(others.empty() ? "" : " and on every evaluation reference")
                                        : worse + "; the basis alone is recommended";
  }
  // The recommended controller is better than no feedforward on every reference evaluated, or
  // there is none. (basis + ΔF is accepted only where it beats the basis, so it fails this only
  // with the basis.)
  out.recommended = decision.accepted ? "basis+deltaf" : "basis";
  out.recommendation_reason = decision.reason;
  if (!basis_worse.empty()) {
    out.recommended = "none";
    out.recommendation_reason = basis_worse + ": the basis does not explain the learned signal (fit residual " +
                                format_number(out.basis_fit.residual_rms) + " of its RMS " + format_number(out.basis_fit.target_rms) +
                                "); no controller is recommended";
  }
  return out;
}

// ---------------------------------------------------------------------------------------------

std::string to_string(TuningMethod method) {
  switch (method) {
    case TuningMethod::kIvBasis: return "iv";
    case TuningMethod::kPolynomialBasis: return "basis";
    case TuningMethod::kMdi: return "mdi";
  }
  return "?";
}

TuningMethod tuning_method_from_string(const std::string& name) {
  if (name == "iv") return TuningMethod::kIvBasis;
  if (name == "basis") return TuningMethod::kPolynomialBasis;
  if (name == "mdi") return TuningMethod::kMdi;
  throw InvalidArgument("method", "expected iv, basis or mdi, got '" + name + "'");
}

IterativeTuner::IterativeTuner(const AxisModel& axis, TuningSpec spec) : axis_(&axis), spec_(std::move(spec)) {
  FFTUNE_CHECK_ARG(axis.plant.is_siso(), "axis", "iterative feedforward tuning is SISO (seeds 001, 003)");
  FFTUNE_CHECK_ARG(axis.structure == FeedforwardStructure::kParallel, "axis",
                   "IV and MDI tuning assume parallel feedforward (u = C_fb e + C_ff r)");
  if (spec_.method == TuningMethod::kMdi) {
    validate(spec_.mdi);
    model_ = mdi_model_part(axis.plant, 1.0, spec_.mdi.structure);
    theta_ = Eigen::VectorXd::Zero(spec_.mdi.taps);
  } else {
    validate(spec_.iv);
    theta_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(spec_.iv.terms.size()));
  }
  FFTUNE_CHECK_ARG(spec_.u_limit > 0.0, "u_limit", "must be > 0");
}

FeedforwardController IterativeTuner::controller() const {
  if (model_) return FeedforwardController::mdi(MdiController{*model_, theta_});
  return FeedforwardController::iv_basis(spec_.iv.terms, theta_, axis_->sample_time_s);
}

void IterativeTuner::submit(const TrialSignals& trial, int reference_index) {
  const auto [rms, mx] = rms_max(trial.e);
  TuningIteration it;
  it.iteration = static_cast<int>(history_.size());
  it.reference_index = reference_index;
  it.rms = rms;
  it.max_abs = mx;
  it.theta = theta_;
  if (model_) {
    const MdiUpdate up = mdi_update(axis_->feedback, MdiController{*model_, theta_}, trial.r, trial.y, trial.e, spec_.mdi);
    it.condition_number = up.condition_number;
    theta_ = up.theta_next;
  } else {
    const IvUpdate up = iv_update(axis_->feedback, theta_, trial.r, trial.y, trial.e, spec_.iv);
    it.condition_number = up.fit.condition_number;
    it.standard_errors = up.fit.standard_errors;
    it.noise_std = up.noise_std;
    it.bootstrap_iterations = up.bootstrap_iterations;
    it.bootstrap_converged = up.bootstrap_converged;
    it.bootstrap_change_se = up.bootstrap_change_se;
    it.warning = up.warning;
    theta_ = up.theta_next;
  }
  history_.push_back(std::move(it));
}

void IterativeTuner::restore(Eigen::VectorXd theta, std::vector<TuningIteration> history) {
  FFTUNE_CHECK_ARG(theta.size() == theta_.size(), "theta",
                   "expected " + std::to_string(theta_.size()) + " parameters, got " + std::to_string(theta.size()));
  require_finite(theta, "theta");
  theta_ = std::move(theta);
  history_ = std::move(history);
}

void validate_schedule(const std::vector<ScheduleEntry>& schedule, double sample_time_s) {
  FFTUNE_CHECK_ARG(!schedule.empty(), "schedule", "is empty");
  for (const ScheduleEntry& s : schedule) {
    FFTUNE_CHECK_ARG(s.reference != nullptr, "schedule", "an entry has no reference");
    FFTUNE_CHECK_ARG(s.iterations >= 1 && s.iterations <= 1000, "schedule", "iterations must be 1…1000");
    require_sample_time(s.reference->position, sample_time_s, "schedule");
  }
}

namespace {

int schedule_length(const std::vector<ScheduleEntry>& schedule) {
  int n = 0;
  for (const ScheduleEntry& s : schedule) n += s.iterations;
  return n;
}

}  // namespace

double divergence_baseline(const std::vector<TuningIteration>& history) {
  if (history.size() < 2) return std::numeric_limits<double>::infinity();
  const TuningIteration& last = history.back();
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k + 1 < history.size(); ++k)
    if (history[k].reference_index == last.reference_index) best = std::min(best, history[k].rms);
  return std::isfinite(best) ? best : history.front().rms;
}

TaskVerdict judge_last_task(const std::vector<TuningIteration>& history, double growth) {
  TaskVerdict v;
  if (history.empty()) return v;
  const TuningIteration& last = history.back();
  const double baseline = divergence_baseline(history);
  if (std::isfinite(last.rms) && !(last.rms > growth * baseline)) return v;
  v.diverged = true;
  // Back to the θ of the best earlier task on this reference (or the first task's).
  bool seen = false;
  for (std::size_t k = 0; k + 1 < history.size(); ++k) {
    if (history[k].reference_index == last.reference_index && (!seen || history[k].rms < history[v.restore].rms)) {
      v.restore = k;
      seen = true;
    }
  }
  const std::size_t task = history.size() - 1;
  v.reason = "task " + std::to_string(task) + " ended with an RMS error of " + format_number(last.rms) +
             (std::isfinite(last.rms) ? ", " + format_number(last.rms / baseline) + " times " +
                                            (seen ? "the best earlier task on this reference" : "the first task's (a new reference)")
                                      : "") +
             " (more than " + format_number(growth) + " times is divergence); θ is back to that of task " + std::to_string(v.restore);
  return v;
}

TuningOutcome run_tuning(IterativeTuner& tuner, Stage& stage, const std::vector<ScheduleEntry>& schedule, const ProgressFn& progress) {
  validate_schedule(schedule, stage.sample_time_s());
  require_siso(stage, "axis");
  FFTUNE_CHECK_ARG(tuner.spec().divergence_growth > 1.0, "divergence_growth", "must be > 1");
  const int total = schedule_length(schedule);
  int task = 0;
  for (std::size_t s = 0; s < schedule.size(); ++s) {
    for (int i = 0; i < schedule[s].iterations; ++i, ++task) {
      const FeedforwardController c = tuner.controller();
      const Signal u = c.feedforward(*schedule[s].reference);
      const double peak = u.samples().cwiseAbs().maxCoeff();
      if (!(peak <= tuner.spec().u_limit))  // never hand out a runaway signal
        return {false, false, "task " + std::to_string(task) + " would need |u_ff| = " + format_number(peak) + ", above u_limit " +
                                  format_number(tuner.spec().u_limit)};
      const TrialSignals t = stage.run({schedule[s].reference->position, u, std::nullopt});
      tuner.submit(t, static_cast<int>(s));
      const auto& h = tuner.history();
      if (const TaskVerdict v = judge_last_task(h, tuner.spec().divergence_growth); v.diverged) {
        tuner.restore(h[v.restore].theta, h);
        return {false, true, v.reason};
      }
      report(progress, static_cast<double>(task + 1) / total, "task " + std::to_string(task + 1));
    }
  }
  return {};
}

// ---------------------------------------------------------------------------------------------

void validate_methods(const std::vector<std::string>& methods) {
  FFTUNE_CHECK_ARG(!methods.empty(), "methods", "no method given");
  const std::set<std::string> known{"zpetc", "zmetc", "nmpzitc", "noilc", "ilc", "basis", "iv", "mdi", "basis_ls", "mdi_ls"};
  std::set<std::string> seen;
  for (const std::string& m : methods) {
    FFTUNE_CHECK_ARG(known.count(m) == 1, "methods",
                     "unknown method '" + m + "' (known: zpetc, zmetc, nmpzitc, noilc, ilc, basis, iv, mdi, basis_ls, mdi_ls)");
    FFTUNE_CHECK_ARG(seen.insert(m).second, "methods", "method '" + m + "' appears twice");
  }
}

CompareResult compare_methods(const AxisModel& axis, Stage& stage, const std::vector<ScheduleEntry>& schedule,
                              const CompareSpec& spec, const ProgressFn& progress) {
  validate_schedule(schedule, axis.sample_time_s);
  require_siso(stage, "axis");
  validate_methods(spec.methods);
  const double T = axis.sample_time_s;
  std::map<std::string, FeedforwardController> fixed;
  std::map<std::string, IterativeTuner> tuners;
  std::optional<Signal> noilc_u;
  std::optional<StateSpace> process;
  NoilcWeights noilc_weights = spec.noilc;
  std::optional<NoilcWeightChoice> noilc_choice;
  // "ilc": seed 000's model-inversion ILC (T_c^{-1} u_fb, NMPZITC), its learned signal carried
  // across reference changes like NOILC's (a new learner on the new reference starts from it).
  bool use_ilc = false;
  std::optional<IlcLearner> ilc;
  IlcSettings ilc_settings;
  ilc_settings.algorithm = IlcAlgorithm::kTcInversion;
  ilc_settings.convergence_tolerance = 0.0;  // keep learning: the comparison runs a fixed schedule
  // The fixed inverses in state space (inversion/approximate_inverse.h), the plant named.
  const auto inverse_of_plant = [&axis](const std::string& m) {
    try {
      return m == "zpetc" ? zpetc(axis.plant) : m == "zmetc" ? zmetc(axis.plant) : nmpzitc(axis.plant);
    } catch (const InvalidArgument& e) {
      if (e.field() != "plant") throw;
      throw InvalidArgument("methods", m + ": the nominal plant " + e.reason());
    }
  };
  for (const std::string& m : spec.methods) {
    if (m == "zpetc" || m == "zmetc" || m == "nmpzitc") fixed.emplace(m, FeedforwardController::model_inverse(m, inverse_of_plant(m)));
    if (m == "noilc" || m == "ilc") {
      const Eigen::Index N = schedule.front().reference->length();
      for (const ScheduleEntry& s : schedule)
        FFTUNE_CHECK_ARG(s.reference->length() == N, "schedule",
                         m + " carries its learned signal from one reference to the next: all references need the same length");
    }
    if (m == "noilc") {
      noilc_u = Signal::zeros(schedule.front().reference->length(), 1, T);
      const LoopSystems loops = loop_systems(axis.plant, axis.feedback);
      process = loops.process_sensitivity;
      noilc_weights = spec.noilc;
      if (spec.noilc_within_range && axis.simulator.input_range) {
        std::vector<Signal> feedback_errors;  // nominal: e₀ = S r, each for its trials (at most 5)
        std::vector<int> trials;
        for (const ScheduleEntry& s : schedule) {
          feedback_errors.push_back(filter_causal(loops.sensitivity, s.reference->position));
          trials.push_back(std::min(s.iterations, 5));
        }
        const InputRange& range = *axis.simulator.input_range;
        const Eigen::VectorXd limit = range.max.cwiseMin(-range.min);
        std::optional<NoilcNoise> noise;
        if (axis.simulator.noise_std.size() == axis.plant.outputs()) noise = NoilcNoise{loops.sensitivity, axis.simulator.noise_std, 1};
        noilc_choice = noilc_weights_within(*process, feedback_errors, limit, spec.noilc, trials, 0.8, noise);
        noilc_weights = noilc_choice->weights;
      }
    }
    if (m == "ilc") use_ilc = true;
    if (m == "basis" || m == "iv" || m == "mdi" || m == "basis_ls" || m == "mdi_ls") {
      TuningSpec ts;
      ts.method = m.rfind("mdi", 0) == 0 ? TuningMethod::kMdi : (m == "iv" ? TuningMethod::kIvBasis : TuningMethod::kPolynomialBasis);
      if (ts.method == TuningMethod::kPolynomialBasis)
        ts.iv.terms = {BasisTerm::kPosition, BasisTerm::kVelocity, BasisTerm::kAcceleration, BasisTerm::kJerk};
      if (m.size() > 3 && m.substr(m.size() - 3) == "_ls") {
        ts.iv.estimator = BasisEstimator::kLeastSquares;
        ts.mdi.estimator = BasisEstimator::kLeastSquares;
      }
      ts.mdi.taps = spec.mdi_taps;
      ts.mdi.structure = spec.mdi_structure;
      tuners.emplace(m, IterativeTuner(axis, ts));
    }
  }
  CompareResult out;
  out.noilc_weights = noilc_weights;
  out.noilc_choice = noilc_choice;
  const int total = schedule_length(schedule);
  int iteration = 0;
  for (std::size_t s = 0; s < schedule.size(); ++s) {
    const Reference& r = *schedule[s].reference;
    for (int i = 0; i < schedule[s].iterations; ++i, ++iteration) {
      CompareIteration row;
      row.iteration = iteration;
      row.reference_index = static_cast<int>(s);
      const std::uint64_t seed = 1000003ull * static_cast<std::uint64_t>(iteration + 1);  // same noise for every method
      auto record = [&](const std::string& m, const TrialSignals& t) {
        const auto [rms, mx] = rms_max(t.e);
        row.rms[m] = rms;
        row.max_abs[m] = mx;
        row.max_u[m] = t.command_peak.size() > 0 ? t.command_peak.maxCoeff()
                       : t.u_ff.length() == t.u_fb.length() ? (t.u_fb.samples() + t.u_ff.samples()).cwiseAbs().maxCoeff()
                                                            : t.u_fb.samples().cwiseAbs().maxCoeff();
        row.saturated_samples[m] = t.saturated_samples.size() > 0 ? t.saturated_samples.sum() : 0;
        if (iteration + 1 == total) out.last_errors.insert_or_assign(m, t.e);
      };
      for (const auto& [m, c] : fixed) record(m, run_controller(c, stage, r, seed));
      if (noilc_u) {
        const TrialSignals t = stage.run({r.position, *noilc_u, seed});
        record("noilc", t);
        noilc_u = noilc_update(*process, *noilc_u, t.e, noilc_weights);
      }
      if (use_ilc) {
        if (i == 0) {
          ilc_settings.max_iterations = schedule[s].iterations + 1;
          Signal base = ilc ? ilc->feedforward() : Signal::zeros(0, 1, T);
          ilc.emplace(axis, r, ilc_settings, std::move(base));
        }
        const TrialSignals t = stage.run({r.position, ilc->feedforward(), seed});
        record("ilc", t);
        if (ilc->status() == IlcStatus::kWaitingForTrial) ilc->submit(t);
      }
      for (auto& [m, tuner] : tuners) {
        const TrialSignals t = run_controller(tuner.controller(), stage, r, seed);
        record(m, t);
        tuner.submit(t, static_cast<int>(s));
      }
      out.iterations.push_back(std::move(row));
      report(progress, static_cast<double>(iteration + 1) / total, "iteration " + std::to_string(iteration + 1));
    }
  }
  for (const auto& [m, c] : fixed) out.controllers.emplace(m, c);
  for (const auto& [m, tuner] : tuners) out.controllers.emplace(m, tuner.controller());
  return out;
}

}  // namespace fftune
