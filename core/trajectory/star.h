#pragma once
/// @file
/// The XY star of seed 002 Fig. 16 (two channels): a triangle wave wrapped radially around a
/// centre — legs at constant speed, sharp outer corners (the velocity turns within one sample,
/// a "nonsmooth" corner with acceleration Δv/T) and inner corners rounded by circular arcs at a
/// low acceleration.
///
/// Defaults reproduce what the paper states: maximum velocity 600 µm/s along the legs, inner
/// corners at 10 cm/s², and at 4 kHz an outer-corner acceleration of 2 v sin(72°)/T = 4.56 m/s²
/// (the paper: 4.6 m/s²) for a five-pointed star; legs of 9.50 µm (outer radius 13.08 µm) make
/// the outer corners 30.5 ms apart at that speed with the rounded inner corners, the spacing of
/// the α-segments of seed 002 Table I. The path starts and
/// ends at rest at an inner vertex, placed at the origin, with ramps at the inner-corner
/// acceleration.

#include "core/trajectory/reference.h"

namespace fftune {

struct StarSpec {
  int points = 5;                         ///< outer vertices ≥ 3
  double outer_radius_m = 13.08e-6;       ///< centre to outer vertex
  double inner_radius_ratio = 0.381966;   ///< inner/outer radius (0.381966: regular pentagram)
  double speed_m_s = 600e-6;              ///< speed along the legs
  double inner_acceleration_m_s2 = 0.1;   ///< centripetal acceleration of the rounded inner corners
                                          ///< and of the start/stop ramps
  double lead_in_s = 0.04;                ///< at rest before the motion
  double dwell_s = 0.04;                  ///< at rest after the motion
};

/// Sampled star (channels x, y, metres) with forward-difference derivatives (reference.h).
/// @throws InvalidArgument naming the field for out-of-range values, or when the rounding arcs
///         do not fit on the legs.
Reference star_reference(const StarSpec& spec, double sample_time_s);

}  // namespace fftune
