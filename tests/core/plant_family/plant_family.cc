#include "tests/core/plant_family/plant_family.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>

#include "core/common/error.h"
#include "core/ff/procedures.h"
#include "core/ilc/learner.h"
#include "core/lti/conversions.h"
#include "core/lti/delay.h"
#include "core/lti/discretize.h"
#include "core/lti/interconnect.h"
#include "core/lti/minimal_realization.h"
#include "core/presets/presets.h"
#include "core/stage/virtual_stage.h"
#include "core/trajectory/fourth_order.h"

namespace fftune::testing {
namespace {

constexpr double kPi = std::numbers::pi;
// A kept loop settles within a trial this long (its slowest closed-loop pole, 8 time constants).
constexpr double kMaxSettlingSamples = 4000.0;

/// Uniform doubles from the 53 high bits of mt19937_64 (whose sequence the standard fixes).
class Draw {
 public:
  explicit Draw(std::uint64_t seed) : engine_(seed) {}
  double uniform(double lo, double hi) { return lo + (hi - lo) * (static_cast<double>(engine_() >> 11) * 0x1.0p-53); }
  double log_uniform(double lo, double hi) { return std::exp(uniform(std::log(lo), std::log(hi))); }
  int integer(int lo, int hi) { return std::min(hi, lo + static_cast<int>(uniform(0.0, 1.0) * (hi - lo + 1))); }
  bool chance(double p) { return uniform(0.0, 1.0) < p; }

 private:
  std::mt19937_64 engine_;
};

Eigen::VectorXd coefficients(std::initializer_list<double> c) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(c.size()));
  Eigen::Index i = 0;
  for (double x : c) v(i++) = x;
  return v;
}

/// ∏ of polynomials (descending powers).
Eigen::VectorXd product(const std::vector<Eigen::VectorXd>& factors) {
  Eigen::VectorXd p = Eigen::VectorXd::Ones(1);
  for (const auto& f : factors) {
    Eigen::VectorXd q = Eigen::VectorXd::Zero(p.size() + f.size() - 1);
    for (Eigen::Index i = 0; i < p.size(); ++i) q.segment(i, f.size()) += p(i) * f;
    p = q;
  }
  return p;
}

/// s²/ω² + 2ζ s/ω + 1.
Eigen::VectorXd mode(double frequency_hz, double zeta) {
  const double w = 2 * kPi * frequency_hz;
  return coefficients({1.0 / (w * w), 2.0 * zeta / w, 1.0});
}

StateSpace continuous_tf(const Eigen::VectorXd& num, const Eigen::VectorXd& den) {
  return to_state_space(TransferFunction::continuous(num, den));
}

double double_mass_antiresonance_hz(const LoopSpec& s) { return s.resonance_hz * std::sqrt(1.0 - s.load_fraction); }

StateSpace continuous_plant(const LoopSpec& s) {
  switch (s.plant) {
    case PlantKind::kRigidMass:
      return continuous_tf(coefficients({1.0}), coefficients({s.mass_kg, 0.0, 0.0}));
    case PlantKind::kCollocatedDoubleMass:
    case PlantKind::kNonCollocatedDoubleMass: {
      const double M = s.mass_kg, m2 = s.load_fraction * M, m1 = M - m2;
      const double wr = 2 * kPi * s.resonance_hz;
      const double k = wr * wr * m1 * m2 / M, c = 2.0 * s.damping * wr * m1 * m2 / M;
      const Eigen::VectorXd den = coefficients({m1 * m2, c * M, k * M, 0.0, 0.0});
      const Eigen::VectorXd num =
          s.plant == PlantKind::kCollocatedDoubleMass ? coefficients({m2, c, k}) : coefficients({c, k});
      return continuous_tf(num, den);
    }
    case PlantKind::kMassSpringDamper: {
      const double wn = 2 * kPi * s.resonance_hz;
      return continuous_tf(coefficients({1.0}), coefficients({s.mass_kg, 2.0 * s.damping * wn * s.mass_kg, wn * wn * s.mass_kg}));
    }
    case PlantKind::kPiezoStage: {
      std::vector<Eigen::VectorXd> zeros, poles;
      for (double f : s.piezo_zeros_hz) zeros.push_back(mode(f, s.damping));
      for (double f : s.piezo_poles_hz) poles.push_back(mode(f, s.damping));
      return continuous_tf(s.static_gain * product(zeros), product(poles));
    }
  }
  throw std::logic_error("plant kind");
}

/// The discrete plant as fftuned realizes it from a typed model.
StateSpace discrete_plant(const LoopSpec& s) {
  StateSpace c = continuous_plant(s);
  if (s.delay == DelayKind::kPade) c = series(to_state_space(pade(s.delay_samples * s.sample_time_s, s.pade_order)), c);
  StateSpace d = discretize_zoh(c, s.sample_time_s);
  if (s.delay == DelayKind::kSamples) {
    d = series(delay_chain(static_cast<int>(std::lround(s.delay_samples)), 1, d.time_base()), d);
  }
  return minimal_realization(d);
}

/// The continuous controller with unit gain factor.
StateSpace continuous_controller(const LoopSpec& s) {
  const double wc = 2 * kPi * s.crossover_hz;
  std::vector<Eigen::VectorXd> num, den;
  auto lead = [&](double zero, double pole) {
    num.push_back(coefficients({1.0 / zero, 1.0}));
    den.push_back(coefficients({1.0 / pole, 1.0}));
  };
  switch (s.controller) {
    case ControllerShape::kPid:  // (s + ωi)/s · lead: PID with a filtered derivative
      num.push_back(coefficients({1.0, wc / 6.0}));
      den.push_back(coefficients({1.0, 0.0}));
      if (s.plant != PlantKind::kMassSpringDamper || s.crossover_hz > s.resonance_hz) lead(wc / 3.0, 3.0 * wc);
      break;
    case ControllerShape::kLeadLag:
      lead(wc / 3.0, 3.0 * wc);
      num.push_back(coefficients({1.0, wc / 8.0}));
      den.push_back(coefficients({1.0, wc / 80.0}));
      break;
    case ControllerShape::kPiDoubleLead:
      num.push_back(coefficients({1.0, wc / 5.0}));
      den.push_back(coefficients({1.0, 0.0}));
      lead(wc / 2.0, 2.0 * wc);
      lead(wc / 2.0, 2.0 * wc);
      break;
    case ControllerShape::kIntegral:
      num.push_back(coefficients({1.0}));
      den.push_back(coefficients({1.0, 0.0}));
      break;
  }
  if (s.notch) {
    const double f = s.plant == PlantKind::kCollocatedDoubleMass ? s.resonance_hz
                     : s.plant == PlantKind::kPiezoStage         ? s.piezo_poles_hz.front()
                                                                 : s.resonance_hz;
    const double w = 2 * kPi * f;
    num.push_back(coefficients({1.0, 2.0 * s.damping * w, w * w}));
    den.push_back(coefficients({1.0, 2.0 * 0.5 * w, w * w}));
  }
  if (s.low_pass) {
    const double w = std::min(6.0 * wc, 0.6 * kPi / s.sample_time_s);
    num.push_back(coefficients({w * w}));
    den.push_back(coefficients({1.0, 2.0 * 0.7 * w, w * w}));
  }
  return continuous_tf(product(num), product(den));
}

double notch_hz(const LoopSpec& s) { return s.plant == PlantKind::kPiezoStage ? s.piezo_poles_hz.front() : s.resonance_hz; }

StateSpace discrete_controller(const LoopSpec& s, const StateSpace& plant) {
  const StateSpace c = continuous_controller(s);
  StateSpace d = [&] {
    switch (s.method) {
      case ControllerMethod::kZoh: return discretize_zoh(c, s.sample_time_s);
      case ControllerMethod::kTustinPrewarp: return discretize_tustin(c, s.sample_time_s, std::min(notch_hz(s), 0.45 / s.sample_time_s));
      case ControllerMethod::kTustin: break;
    }
    return discretize_tustin(c, s.sample_time_s);
  }();
  // |L| = 1 at the crossover on the discrete loop.
  const std::complex<double> z = d.time_base().frequency_point(s.crossover_hz);
  const double gain = 1.0 / std::abs(plant.evaluate(z)(0, 0) * d.evaluate(z)(0, 0));
  d = StateSpace(d.A(), d.B(), gain * d.C(), gain * d.D(), d.time_base());
  if (s.typed_as_tf) d = to_state_space(to_transfer_function(d));
  return minimal_realization(d);
}

/// Samples the closed loop needs to settle: 8 time constants of its slowest pole.
double settling_samples(const GeneratedLoop& loop) {
  const Eigen::VectorXcd p = feedback(loop.plant, loop.feedback).poles();
  double slowest = 0.0;
  for (Eigen::Index i = 0; i < p.size(); ++i) slowest = std::max(slowest, std::abs(p(i)));
  return slowest <= 0.0 ? 0.0 : 8.0 / -std::log(slowest);
}

Reference loop_reference(const LoopSpec& s, double duration_scale, double settle_samples) {
  const double T = s.sample_time_s;
  // The move: 15 equal phases of length t (snap, jerk, acceleration and velocity plateaus of one
  // length), slow against the loop (≥ 3 crossover periods) and the first flexible mode.
  double slowest = 4.0 / s.crossover_hz;
  if (s.resonance_hz > 0.0) slowest = std::max(slowest, 30.0 / s.resonance_hz);
  const double move_s = duration_scale * std::clamp(slowest, 300 * T, 1500 * T);
  const double t = move_s / 15.0;
  const double distance = s.static_gain > 0.0 ? 1e-5 : 1e-2;
  const double snap = distance / (64.0 * std::pow(t, 4)) * 1.0001;
  // Rest after the move until the loop has settled: learning assumes a trial that ends at rest.
  FourthOrderSpec spec{distance, 8 * snap * t * t * t * 1.0001, 2 * snap * t * t * 1.0001, snap * t * 1.0001, snap, 25 * T,
                       std::max(150.0, settle_samples) * T};
  return plan_fourth_order(spec, T).reference;
}

Reference empty_reference(double T) {
  const Signal z = Signal::zeros(0, 1, T);
  return Reference{z, z, z, z, z};
}

AxisModel axis_of(const GeneratedLoop& loop) {
  const double T = loop.spec.sample_time_s;
  VirtualStageConfig sim{loop.plant, loop.feedback, FeedforwardStructure::kParallel, Eigen::VectorXd::Zero(1), 1, std::nullopt};
  return AxisModel{"generated", loop.description, T, loop.plant, loop.feedback, FeedforwardStructure::kParallel, sim,
                   loop.spec.static_gain > 0.0 && loop.spec.plant == PlantKind::kPiezoStage ? "V" : "N", "m"};
}

std::string format(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

}  // namespace

std::string to_string(PlantKind kind) {
  switch (kind) {
    case PlantKind::kRigidMass: return "rigid mass";
    case PlantKind::kCollocatedDoubleMass: return "collocated double mass";
    case PlantKind::kNonCollocatedDoubleMass: return "non-collocated double mass";
    case PlantKind::kMassSpringDamper: return "mass-spring-damper";
    case PlantKind::kPiezoStage: return "piezo stage";
  }
  return "?";
}

std::string to_string(ControllerShape shape) {
  switch (shape) {
    case ControllerShape::kPid: return "PID";
    case ControllerShape::kLeadLag: return "lead-lag";
    case ControllerShape::kPiDoubleLead: return "PI + double lead";
    case ControllerShape::kIntegral: return "integral";
  }
  return "?";
}

std::string to_string(ControllerMethod method) {
  switch (method) {
    case ControllerMethod::kTustin: return "Tustin";
    case ControllerMethod::kTustinPrewarp: return "Tustin (prewarped)";
    case ControllerMethod::kZoh: return "ZOH";
  }
  return "?";
}

LoopSpec draw_loop(std::uint64_t seed) {
  Draw r(seed * 0x9E3779B97F4A7C15ull + 12345u);
  LoopSpec s;
  s.seed = seed;
  const double kind = r.uniform(0.0, 1.0);
  s.plant = kind < 0.2    ? PlantKind::kRigidMass
            : kind < 0.4  ? PlantKind::kCollocatedDoubleMass
            : kind < 0.65 ? PlantKind::kNonCollocatedDoubleMass
            : kind < 0.8  ? PlantKind::kMassSpringDamper
                          : PlantKind::kPiezoStage;
  s.sample_time_s = r.log_uniform(50e-6, 2e-3);
  const double nyquist = 0.5 / s.sample_time_s;
  s.mass_kg = r.log_uniform(1e-3, 1e3);
  s.damping = r.uniform(0.01, 0.1);
  s.load_fraction = r.uniform(0.1, 0.9);
  switch (s.plant) {
    case PlantKind::kRigidMass: break;
    case PlantKind::kCollocatedDoubleMass:
    case PlantKind::kNonCollocatedDoubleMass: s.resonance_hz = nyquist * r.log_uniform(0.08, 0.6); break;
    case PlantKind::kMassSpringDamper:
      s.resonance_hz = nyquist * r.log_uniform(0.005, 0.3);
      s.static_gain = 1.0 / (s.mass_kg * std::pow(2 * kPi * s.resonance_hz, 2));
      break;
    case PlantKind::kPiezoStage: {
      s.mass_kg = std::numeric_limits<double>::quiet_NaN();
      s.static_gain = r.log_uniform(1e-7, 1e-4);
      s.resonance_hz = nyquist * r.log_uniform(0.05, 0.4);
      s.piezo_poles_hz.push_back(s.resonance_hz);
      const int pairs = r.integer(2, 3);
      double f = s.resonance_hz;
      for (int i = 0; i < pairs; ++i) {
        f *= r.uniform(1.15, 1.6);
        s.piezo_zeros_hz.push_back(f);
        f *= r.uniform(1.1, 1.5);
        s.piezo_poles_hz.push_back(f);
      }
      break;
    }
  }
  const double delay = r.uniform(0.0, 1.0);
  if (delay < 0.25) {
    s.delay = DelayKind::kNone;
  } else if (delay < 0.6) {
    s.delay = DelayKind::kSamples;
    s.delay_samples = r.integer(1, 5);
  } else {
    s.delay = DelayKind::kPade;
    s.delay_samples = r.uniform(0.2, 5.0);
    s.pade_order = r.integer(1, 3);
  }
  const bool static_gain = s.static_gain > 0.0;
  if (s.plant == PlantKind::kPiezoStage) {
    s.controller = ControllerShape::kIntegral;
  } else if (s.plant == PlantKind::kMassSpringDamper) {
    s.controller = r.chance(0.5) ? ControllerShape::kIntegral : ControllerShape::kPid;
  } else {
    const double c = r.uniform(0.0, 1.0);
    s.controller = c < 0.4 ? ControllerShape::kPid : c < 0.7 ? ControllerShape::kLeadLag : ControllerShape::kPiDoubleLead;
  }
  const bool flexible = s.plant == PlantKind::kCollocatedDoubleMass || s.plant == PlantKind::kNonCollocatedDoubleMass ||
                        s.plant == PlantKind::kPiezoStage;
  s.notch = flexible && r.chance(s.plant == PlantKind::kCollocatedDoubleMass ? 0.5 : 0.8);
  s.low_pass = r.chance(0.7);
  const double m = r.uniform(0.0, 1.0);
  s.method = m < 0.45 ? ControllerMethod::kTustin : m < 0.65 ? ControllerMethod::kTustinPrewarp : ControllerMethod::kZoh;
  if (s.method == ControllerMethod::kTustinPrewarp && !s.notch) s.method = ControllerMethod::kTustin;
  s.typed_as_tf = r.chance(0.5);
  // Crossover: below what the delay (30° of phase), the sampling and the first mode allow.
  const double T = s.sample_time_s;
  const double lag_s = s.delay_samples * T + 0.5 * T + (s.method == ControllerMethod::kZoh ? 0.5 * T : 0.0);
  double f_max = std::min(0.15 * nyquist, 30.0 / (360.0 * lag_s));
  switch (s.plant) {
    case PlantKind::kRigidMass: break;
    case PlantKind::kCollocatedDoubleMass: f_max = std::min(f_max, 0.5 * double_mass_antiresonance_hz(s)); break;
    case PlantKind::kNonCollocatedDoubleMass: f_max = std::min(f_max, 0.25 * s.resonance_hz); break;
    case PlantKind::kMassSpringDamper:
      f_max = s.controller == ControllerShape::kIntegral ? std::min(f_max, 0.3 * s.resonance_hz) : f_max;
      break;
    case PlantKind::kPiezoStage: f_max = std::min(f_max, 0.25 * s.resonance_hz); break;
  }
  s.crossover_hz = f_max * r.uniform(0.3, 1.0);
  if (s.plant == PlantKind::kMassSpringDamper && s.controller == ControllerShape::kPid) {
    s.crossover_hz = std::max(s.crossover_hz, std::min(f_max, 2.0 * s.resonance_hz));
  }
  (void)static_gain;
  return s;
}

GeneratedLoop build_loop(const LoopSpec& spec) {
  const double T = spec.sample_time_s;
  GeneratedLoop loop{spec, "", StateSpace::gain(Eigen::MatrixXd::Ones(1, 1), TimeBase::discrete(T)),
                     StateSpace::gain(Eigen::MatrixXd::Ones(1, 1), TimeBase::discrete(T)), false, "", 0.0, 0.0, 0.0,
                     0.0, empty_reference(T), 0.0, 0.0};
  std::string d = "seed " + std::to_string(spec.seed) + ": " + to_string(spec.plant);
  if (std::isfinite(spec.mass_kg)) d += ", " + format("%.3g", spec.mass_kg) + " kg";
  if (spec.resonance_hz > 0) d += ", mode " + format("%.4g", spec.resonance_hz) + " Hz";
  if (spec.plant != PlantKind::kRigidMass) d += ", zeta " + format("%.3f", spec.damping);
  if (spec.static_gain > 0) d += ", static gain " + format("%.3g", spec.static_gain);
  if (spec.delay == DelayKind::kSamples) d += ", delay " + format("%.0f", spec.delay_samples) + " T (exact)";
  if (spec.delay == DelayKind::kPade) d += ", delay " + format("%.2f", spec.delay_samples) + " T (Pade " + std::to_string(spec.pade_order) + ")";
  d += ", T " + format("%.3g", T * 1e6) + " us; " + to_string(spec.controller) + (spec.notch ? " + notch" : "") +
       (spec.low_pass ? " + low-pass" : "") + ", " + to_string(spec.method) + (spec.typed_as_tf ? " (as tf)" : "") + ", fc " +
       format("%.4g", spec.crossover_hz) + " Hz";
  loop.description = d;
  if (spec.plant == PlantKind::kRigidMass || spec.plant == PlantKind::kCollocatedDoubleMass ||
      spec.plant == PlantKind::kNonCollocatedDoubleMass)
    loop.rigid_body_mass_kg = spec.mass_kg;
  if (spec.static_gain > 0.0) loop.stiffness = 1.0 / spec.static_gain;
  try {
    loop.plant = discrete_plant(spec);
    loop.feedback = discrete_controller(spec, loop.plant);
    const LoopAnalysis a = analyze_loop(loop.plant, loop.feedback, std::min(0.1, spec.crossover_hz / 1000.0), 0.0, 4000);
    const SisoMargins& m = a.channels.front();
    loop.phase_margin_deg = std::numeric_limits<double>::infinity();
    for (const auto& g : m.gain_crossovers) {
      if (g.phase_margin_deg < loop.phase_margin_deg) {
        loop.phase_margin_deg = g.phase_margin_deg;
        loop.bandwidth_hz = g.frequency_hz;
      }
    }
    loop.gain_margin_db = std::numeric_limits<double>::infinity();
    for (const auto& p : m.phase_crossovers) loop.gain_margin_db = std::min(loop.gain_margin_db, std::abs(p.gain_margin_db));
    d += "; PM " + format("%.1f", loop.phase_margin_deg) + " deg, GM " + format("%.1f", loop.gain_margin_db) + " dB";
    loop.description = d;
    if (!a.closed_loop_stable) {
      loop.rejection = "closed loop unstable (spectral radius " + format("%.6f", a.closed_loop_spectral_radius) + ")";
    } else if (m.gain_crossovers.empty()) {
      loop.rejection = "no gain crossover";
    } else if (loop.phase_margin_deg < 25.0) {
      loop.rejection = "PM " + format("%.1f", loop.phase_margin_deg) + " deg < 25";
    } else if (loop.gain_margin_db < 3.0) {
      loop.rejection = "GM " + format("%.2f", loop.gain_margin_db) + " dB < 3";
    } else if (const double settle = settling_samples(loop); settle > kMaxSettlingSamples) {
      loop.rejection = "the closed loop needs " + format("%.0f", settle) + " samples to settle (more than " +
                       format("%.0f", kMaxSettlingSamples) + " for a trial)";
    } else {
      loop.kept = true;
      loop.settling_samples = settle;
      loop.reference = loop_reference(spec, 1.0, settle);
    }
  } catch (const std::exception& e) {
    loop.rejection = std::string("design failed: ") + e.what();
  }
  return loop;
}

std::vector<GeneratedLoop> kept_loops(std::uint64_t first_seed, int count, int* drawn) {
  std::vector<GeneratedLoop> out;
  std::uint64_t seed = first_seed;
  for (; static_cast<int>(out.size()) < count; ++seed) {
    GeneratedLoop loop = build_loop(draw_loop(seed));
    if (loop.kept) out.push_back(std::move(loop));
  }
  if (drawn) *drawn = static_cast<int>(seed - first_seed);
  return out;
}

bool LoopOutcome::all_ok() const {
  return std::all_of(checks.begin(), checks.end(), [](const CheckOutcome& c) { return c.ok; });
}

namespace {

template <typename F>
CheckOutcome guarded(const std::string& name, F&& f) {
  CheckOutcome out{name, false, false, "", "", 0.0};
  try {
    f(out);
  } catch (const InvalidArgument& e) {
    out.note.clear();
    out.ok = false;
    out.refused = e.field() == "plant" || e.field() == "algorithm";
    out.reason = std::string(out.refused ? "refused: " : "error: ") + e.what();
  } catch (const std::exception& e) {
    out.ok = false;
    out.reason = std::string("error: ") + e.what();
  }
  return out;
}

}  // namespace

LoopOutcome check_loop(const GeneratedLoop& loop, const CheckSpec& spec) {
  LoopOutcome out;
  const AxisModel axis = axis_of(loop);
  const Reference& reference = loop.reference;
  for (const IlcAlgorithm algorithm : {IlcAlgorithm::kTcInversion, IlcAlgorithm::kModelInversion, IlcAlgorithm::kNoilc}) {
    out.checks.push_back(guarded(to_string(algorithm), [&](CheckOutcome& c) {
      IlcSettings settings;
      settings.algorithm = algorithm;
      settings.max_iterations = spec.ilc_iterations + 1;
      settings.convergence_tolerance = 0.0;
      IlcLearner learner(axis, reference, settings);
      if (!learner.notes().empty()) c.note = learner.notes().front();
      VirtualStage stage(axis.simulator);
      run_ilc(learner, stage, spec.ilc_iterations + 1);
      const auto& h = learner.history();
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t i = 1; i < h.size(); ++i) best = std::min(best, h[i].rms(0));
      c.figure = h.front().rms(0) / best;
      c.ok = c.figure >= spec.ilc_reduction;
      if (!c.ok) {
        c.reason = "rms reduced only " + format("%.3g", c.figure) + "x in " + std::to_string(h.size() - 1) + " iterations";
        if (learner.status() == IlcStatus::kDiverged) c.reason += " (" + learner.status_reason() + ")";
      }
    }));
  }
  // The pipeline on the training reference, evaluated on a second, faster move.
  PipelineResult pipeline;
  bool pipeline_ran = false;
  BasisSpec basis;
  if (loop.stiffness > 0.0)
    basis.terms = {BasisTerm::kPosition, BasisTerm::kVelocity, BasisTerm::kAcceleration, BasisTerm::kJerk, BasisTerm::kSnap};
  out.checks.push_back(guarded("pipeline", [&](CheckOutcome& c) {
    PipelineSpec ps;
    ps.ilc.max_iterations = spec.pipeline_ilc_iterations;
    ps.search.d_max = spec.deltaf_d_max;
    ps.search.m_max = spec.deltaf_m_max;
    ps.search.n_max = spec.deltaf_n_max;
    ps.basis = basis;
    VirtualStage stage(axis.simulator);
    const Reference other = loop_reference(loop.spec, 0.7, loop.settling_samples);
    pipeline = run_pipeline(axis, stage, reference, {other}, ps, nullptr);
    pipeline_ran = true;
    // The recommended controller is never worse than the basis alone on any reference, and there
    // is one (the basis better than no feedforward).
    double worst = 0.0;
    for (int index = 0; index <= 1; ++index) {
      double basis_rms = 0.0, recommended_rms = 0.0;
      for (const auto& st : pipeline.stages) {
        if (st.reference_index != index) continue;
        if (st.name == "basis") basis_rms = st.rms;
        if (st.name == "basis+deltaf") recommended_rms = st.rms;
      }
      if (pipeline.recommended != "basis+deltaf") recommended_rms = basis_rms;
      worst = std::max(worst, recommended_rms / basis_rms);
    }
    c.figure = worst;
    c.ok = worst <= 1.0 && pipeline.recommended != "none";
    if (pipeline.recommended == "basis" && pipeline.basis_deltaf) c.note = pipeline.deltaf_decision.reason;
    if (pipeline.recommended == "none") c.reason = pipeline.recommendation_reason;
    else if (!c.ok) c.reason = "the recommended " + pipeline.recommended + " is " + format("%.3g", worst) + "x the rms of basis alone on a reference";
  }));
  out.checks.push_back(guarded("coefficient", [&](CheckOutcome& c) {
    if (!pipeline_ran) {
      c.reason = "no pipeline result";
      return;
    }
    auto coefficient = [&](BasisTerm term) {
      for (std::size_t i = 0; i < basis.terms.size(); ++i)
        if (basis.terms[i] == term) return pipeline.basis_fit.coefficients(static_cast<Eigen::Index>(i));
      throw std::logic_error("no basis term " + to_string(term));
    };
    const bool by_mass = loop.rigid_body_mass_kg > 0.0;
    const double truth = by_mass ? loop.rigid_body_mass_kg : loop.stiffness;
    const double fitted = coefficient(by_mass ? BasisTerm::kAcceleration : BasisTerm::kPosition);
    c.figure = std::abs(fitted - truth) / truth;
    c.ok = c.figure <= spec.coefficient_tolerance;
    if (!c.ok)
      c.reason = std::string(by_mass ? "acceleration" : "position") + " coefficient " + format("%.5g", fitted) + " vs " +
                 format("%.5g", truth) + " (" + format("%.2f", 100 * c.figure) + " %)";
  }));
  out.checks.push_back(guarded("iv_tuning", [&](CheckOutcome& c) {
    TuningSpec ts;
    if (loop.stiffness > 0.0) {
      ts.method = TuningMethod::kPolynomialBasis;
      ts.iv.terms = {BasisTerm::kPosition, BasisTerm::kVelocity, BasisTerm::kAcceleration, BasisTerm::kJerk};
    }
    IterativeTuner tuner(axis, ts);
    VirtualStage stage(axis.simulator);
    const TuningOutcome o = run_tuning(tuner, stage, {{&reference, spec.iv_tasks}}, nullptr);
    const auto& h = tuner.history();
    c.figure = h.front().rms / h.back().rms;
    c.ok = o.completed && h.back().rms < h.front().rms;
    if (!c.ok) c.reason = o.completed ? "the error did not decrease (" + format("%.3g", c.figure) + "x)" : o.reason;
  }));
  return out;
}

}  // namespace fftune::testing
