#include "server/jobs/ilc_params.h"

namespace fftune::server::ilc_params {

const ParamTable<LearningSpec>& learning() {
  static const ParamTable<LearningSpec> t = [] {
    ParamTable<LearningSpec> p;
    p.integer("iterations", &LearningSpec::iterations, 2, 1000, "learning iterations per bandwidth (candidate)")
        .number("gamma", &LearningSpec::gamma, above(0), at_most(1), "learning gain γ (seed 002 eq. 8)")
        .integer("support", &LearningSpec::support, 1, 100000, "Gaussian Q support N_Q (samples)")
        .number("u_limit", &LearningSpec::u_limit, std::nullopt, std::nullopt,
                "the largest |feedforward| handed to the stage (input unit); default unlimited")
        .number("convergence_tolerance", &LearningSpec::convergence_tolerance, at_least(0), below(1),
                "0: run every iteration (a candidate converged if it did not diverge); > 0: seed 002 sec. IV-B-2, iterate (up to "
                "iterations) until the RMS error changes by less than this fraction, then confirm_iterations more that must not "
                "raise it by 10x this fraction")
        .integer("confirm_iterations", &LearningSpec::confirm_iterations, 1, 100,
                 "with convergence_tolerance: iterations after settling that must keep it");
    return p;
  }();
  return t;
}

const ParamTable<SegmentDetection>& detection() {
  static const ParamTable<SegmentDetection> t = [] {
    ParamTable<SegmentDetection> p(SegmentDetection{0.0});
    p.number("mad_factor", &SegmentDetection::mad_factor, std::nullopt, std::nullopt,
             "threshold: median + mad_factor · 1.4826 · MAD of the high-band energy")
        .number("min_fraction", &SegmentDetection::min_fraction, std::nullopt, std::nullopt, "… and at least this fraction of its maximum")
        .number("merge_gap_s", &SegmentDetection::merge_gap_s, std::nullopt, std::nullopt, "segments closer than this are joined (s)")
        .number("frequency_fraction", &SegmentDetection::frequency_fraction, std::nullopt, std::nullopt,
                "a segment's frequency: the highest above Ω*_LTI holding this fraction of the column's peak")
        .integer("smoothing_samples", &SegmentDetection::smoothing_samples, 1, 1000,
                 "centred moving average of the high-band energy before the threshold (samples)");
    return p;
  }();
  return t;
}

const ParamTable<BandwidthSearchSpec>& bandwidth_search() {
  static const ParamTable<BandwidthSearchSpec> t = [] {
    ParamTable<BandwidthSearchSpec> p;
    p.number("start_hz", &BandwidthSearchSpec::start_hz, above(0), std::nullopt, "the first Gaussian Q bandwidth (Hz)")
        .number("step_hz", &BandwidthSearchSpec::step_hz, above(0), std::nullopt, "the increment (Hz)")
        .number("max_hz", &BandwidthSearchSpec::max_hz, at_least(0), std::nullopt, "the last bandwidth tried (Hz); 0: the Nyquist frequency")
        .choice("excitation", &BandwidthSearchSpec::excitation, names::search_excitations(),
                "what each step learns on: the reference, or (seed 002 sec. IV-B-2) a step of its range on every axis at a tenth of "
                "its length, which excites all frequencies")
        .include(&BandwidthSearchSpec::learning, learning());
    return p;
  }();
  return t;
}

const ParamTable<WvtfParams>& wvtf() {
  static const ParamTable<WvtfParams> t = [] {
    ParamTable<WvtfParams> p;
    p.integer("window", &WvtfParams::window, 1, 4096, "N_W (samples); 2 N_W + 1 must not exceed the trial's length")
        .include(&WvtfParams::detection, detection());
    return p;
  }();
  return t;
}

const ParamTable<LtvTuningSpec>& ltv_q_tuning() {
  static const ParamTable<BandwidthSearchSpec> search = [] {
    ParamTable<BandwidthSearchSpec> p;
    p.number("start_hz", &BandwidthSearchSpec::start_hz, above(0), std::nullopt, "search start (Hz)")
        .number("step_hz", &BandwidthSearchSpec::step_hz, above(0), std::nullopt, "search step (Hz)");
    return p;
  }();
  static const ParamTable<LtvTuningSpec> t = [] {
    ParamTable<LtvTuningSpec> p;
    p.optional("lti_bandwidth_hz", &LtvTuningSpec::lti_bandwidth_hz, above(0), std::nullopt,
               "Ω*_LTI if known (Hz); else a Q-bandwidth search finds it")
        .include(&LtvTuningSpec::search, search)
        .integer("wigner_window", &LtvTuningSpec::wigner_window, 1, 4096, "N_W (samples)")
        .list("beta_fractions", &LtvTuningSpec::beta_fractions, 50, above(0), std::nullopt, "Ω_β / Ω*_LTI tried")
        .list("alpha_factors", &LtvTuningSpec::alpha_factors, 50, above(0), std::nullopt, "Ω_α / Ω*_LTI tried")
        .list("alpha_widths", &LtvTuningSpec::alpha_widths, 50, at_least(1), at_most(100000), "N_α tried (samples)")
        .integer("smoothing_samples", &LtvTuningSpec::smoothing_samples, 0, 10000, "smoothing of the profile (samples)")
        .include(&LtvTuningSpec::learning, learning())
        .include(&LtvTuningSpec::detection, detection());
    return p;
  }();
  return t;
}

const ParamTable<NoilcParams>& noilc() {
  static const ParamTable<NoilcParams> t = [] {
    ParamTable<NoilcParams> p;
    p.integer("iterations", &NoilcParams::iterations, 1, 1000, "learning iterations (trials) on the virtual stage")
        .number("we", &NoilcParams::we, above(0), std::nullopt, "error weight W_e (seed 003 Theorem 1)")
        .optional("wu", &NoilcParams::wu, at_least(0), std::nullopt,
                  "input weight W_u; absent: the smallest that keeps the feedforward within 80 % of the axis's input range (0 on an "
                  "axis without one)")
        .number("wdu", &NoilcParams::wdu, at_least(0), std::nullopt, "input-change weight W_Δu")
        .number("gamma", &NoilcParams::gamma, above(0), at_most(1), "learning gain");
    return p;
  }();
  return t;
}

}  // namespace fftune::server::ilc_params
