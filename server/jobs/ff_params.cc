#include "server/jobs/ff_params.h"

namespace fftune::server::ff_params {

namespace {

constexpr const char* kEstimator =
    "how θ is estimated from each task: bootstrapped instrumental variables (unbiased under noise), or least squares (iv, ls: short forms)";
constexpr const char* kULimit = "the largest |u_ff| handed to the stage (input unit); default unlimited";

const ParamTable<IvSettings>& iv_settings() {
  static const ParamTable<IvSettings> t = [] {
    ParamTable<IvSettings> p;
    p.choice("estimator", &IvSettings::estimator, names::estimators(), kEstimator)
        .integer("bootstrap_iterations", &IvSettings::bootstrap_iterations, 1, 100, "M of seed 001 Procedure 1");
    return p;
  }();
  return t;
}

const ParamTable<MdiSettings>& mdi_settings() {
  static const ParamTable<MdiSettings> t = [] {
    ParamTable<MdiSettings> p;
    p.choice("estimator", &MdiSettings::estimator, names::estimators(), kEstimator)
        .integer("taps", &MdiSettings::taps, 1, 64, "FIR taps n")
        .number("we", &MdiSettings::we, above(0), std::nullopt, "error weight")
        .number("wu", &MdiSettings::wu, at_least(0), std::nullopt, "input weight")
        .number("wdu", &MdiSettings::wdu, at_least(0), std::nullopt, "input-change weight")
        .choice("structure", &MdiSettings::structure, names::mdi_structures(),
                "literal: C_mb = A/(z^d B_s) with d = deg A − deg B_s (seed 003 eq. 16, 33) and taps z^-1 … z^-n (eq. 17); shifted: the "
                "same taps one sample earlier (d one less), the default: on feng-piezo the paper's IV estimator diverges with the "
                "literal form (docs/reproductions.md)");
    return p;
  }();
  return t;
}

ParamTable<TuningSpec> tuning_table(TuningMethod method) {
  TuningSpec start;
  start.method = method;
  ParamTable<TuningSpec> p(start);
  if (method == TuningMethod::kMdi) p.include(&TuningSpec::mdi, mdi_settings());
  else p.include(&TuningSpec::iv, iv_settings());
  p.number("u_limit", &TuningSpec::u_limit, above(0), std::nullopt, kULimit);
  return p;
}

}  // namespace

const ParamTable<TuningSpec>& tuning(TuningMethod method) {
  static const ParamTable<TuningSpec> iv = tuning_table(TuningMethod::kIvBasis);
  static const ParamTable<TuningSpec> mdi = tuning_table(TuningMethod::kMdi);
  return method == TuningMethod::kMdi ? mdi : iv;
}

const ParamTable<PipelineSpec>& pipeline() {
  static const ParamTable<IlcSettings> ilc = [] {
    PipelineSpec spec;
    ParamTable<IlcSettings> p(spec.ilc);
    p.integer("ilc_iterations", &IlcSettings::max_iterations, 1, 100, "iterations of each learning phase");
    return p;
  }();
  static const ParamTable<DeltaFSearchSpec> search = [] {
    PipelineSpec spec;
    ParamTable<DeltaFSearchSpec> p(spec.search);
    p.number("pole_margin", &DeltaFSearchSpec::pole_margin, at_least(0), below(1),
             "a ΔF candidate counts as stable only with every pole within |z| <= 1 - pole_margin (0.001: a time constant of at "
             "most 1000 samples; 0: seed 000's search)");
    return p;
  }();
  static const ParamTable<PipelineSpec> t = [] {
    ParamTable<PipelineSpec> p;
    p.include(&PipelineSpec::ilc, ilc)
        .flag("pad_references", &PipelineSpec::pad_references,
              "add the rest a reference that starts or ends moving lacks before learning (result padding); false: run on the "
              "references as given")
        .include(&PipelineSpec::search, search)
        .choice("deltaf_selection", &PipelineSpec::deltaf_selection, names::deltaf_selections(),
                "the ΔF the controller uses: the smallest output error over every (d, m, n), or seed 000's rule — the smallest d "
                "where the best-per-d curve reaches within 10 % of its floor; both are reported");
    return p;
  }();
  return t;
}

const ParamTable<CompareSpec>& compare() {
  static const ParamTable<NoilcWeights> noilc = [] {
    ParamTable<NoilcWeights> p;
    p.number("we", &NoilcWeights::we, std::nullopt, std::nullopt, "NOILC error weight")
        .number("wu", &NoilcWeights::wu, std::nullopt, std::nullopt, "NOILC input weight")
        .number("wdu", &NoilcWeights::wdu, std::nullopt, std::nullopt, "NOILC input-change weight");
    return p;
  }();
  static const ParamTable<CompareSpec> t = [] {
    ParamTable<CompareSpec> p;
    p.include(&CompareSpec::noilc, noilc)
        .integer("taps", &CompareSpec::mdi_taps, 1, 64, "MDI FIR taps")
        .choice("mdi_structure", &CompareSpec::mdi_structure, names::mdi_structures(), "MDI structure, as mdi_ilc's structure")
        .flag("noilc_within_range", &CompareSpec::noilc_within_range,
              "raise NOILC's wu to the smallest value (10^-12 … 1 × we ‖SP‖²∞) that keeps its feedforward within 80 % of the axis's "
              "input range on the nominal model (with wu = wdu = 0 the update inverts the trial's last samples without bound)");
    return p;
  }();
  return t;
}

}  // namespace fftune::server::ff_params
