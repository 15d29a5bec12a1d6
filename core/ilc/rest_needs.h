#pragma once
/// @file
/// The rest a learning trial needs around its move (issue 18 item 4). Model-inversion learning
/// anticipates: the inverse of T_c runs its relative degree r samples ahead, and the anticausal
/// response of its non-minimum-phase zeros z_u reaches back before the move; after the move the
/// loop needs time to settle, or the trial ends with an error the learning can only inherit.
///   lead-in needed = r + ⌈ln 10³ / ln |z_u|⌉ + extra_lead + 2   (z_u: the NMP zero nearest the circle)
///   dwell needed   = r + ⌈10 / (2π f_c T)⌉ + ⌈ln 10³ / ln |z_u|⌉   (f_c: the headline crossover)
/// each bounded by a quarter of the reference (at least 8 samples). SISO loops only.

#include <Eigen/Core>
#include <string>

#include "core/presets/presets.h"
#include "core/trajectory/reference.h"

namespace fftune {

struct RestNeeds {
  Eigen::Index lead_in_needed = 0, dwell_needed = 0;
  Eigen::Index lead_in_present = 0, dwell_present = 0;  ///< samples at rest the reference has
  int relative_degree = 0;                               ///< of T_c
  Eigen::Index nmp_preview = 0;                          ///< ⌈ln 10³ / ln |z_u|⌉ (0 without NMP zeros)
  double crossover_hz = 0.0;                             ///< headline crossover (NaN if none)
  Eigen::Index lead_in_missing() const { return lead_in_needed > lead_in_present ? lead_in_needed - lead_in_present : 0; }
  Eigen::Index dwell_missing() const { return dwell_needed > dwell_present ? dwell_needed - dwell_present : 0; }
  /// What is missing in a control engineer's words ("" when nothing is).
  std::string describe(double sample_time_s) const;
};

/// Samples at rest at the start (at_end: the end) of a reference: every derivative 1…4 zero
/// (to 1e-12 of its largest).
Eigen::Index rest_samples(const Reference& reference, bool at_end);

/// What the loop needs, before any reference (the T_c inverse and the loop analysis: computed
/// once for several references). @param extra_lead samples of preview a feedforward adds beyond
/// the inverse's (ΔF's d_max).
/// @throws InvalidArgument("plant") for a MIMO axis or a T_c without an inverse.
RestNeeds loop_rest_needs(const AxisModel& axis, int extra_lead = 0);
/// loop's needs for this reference: bounded by a quarter of it, and the rest it has filled in.
RestNeeds rest_needs(RestNeeds loop, const Reference& reference);
/// rest_needs(loop_rest_needs(axis, extra_lead), reference).
RestNeeds rest_needs(const AxisModel& axis, const Reference& reference, int extra_lead = 0);

/// The reference with `lead_in` samples at its first position before it and `dwell` at its last
/// after it (derivatives 0 there).
Reference padded_reference(const Reference& reference, Eigen::Index lead_in, Eigen::Index dwell);

}  // namespace fftune
