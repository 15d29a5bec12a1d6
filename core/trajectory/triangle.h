#pragma once
/// @file
/// Triangle waves: the raster-scan reference of seed 002 Fig. 2 and the references r1–r3 of
/// seed 003 Fig. 8 (10 Hz, 1.5 µm / 2 µm peak to peak, and a 0.01 s delayed copy).

#include "core/trajectory/reference.h"

namespace fftune {

/// p(t) = A · tri((t − delay)/P) on 0 ≤ t − delay < periods · P, else 0, where tri rises
/// linearly from 0 to 1 over the first half period and falls back to 0 over the second: range
/// [0, A], velocity ±2A/P, accelerations impulses (2·2A/P/T on a sample, seed 002 Fig. 2).
struct TriangleSpec {
  double period_s;       ///< P > 0
  double amplitude;      ///< A, peak to peak (m); may be negative
  int periods = 1;       ///< number of periods ≥ 1
  double delay_s = 0.0;  ///< time at rest (at 0) before the first period, ≥ 0
  double dwell_s = 0.0;  ///< time at rest after the last period, ≥ 0
};

/// Sampled at t = kT; derivatives by forward differences (reference.h).
/// @throws InvalidArgument naming the field for non-finite or out-of-range values, or if the
///         period is shorter than 4 samples.
Reference triangle_reference(const TriangleSpec& spec, double sample_time_s);

}  // namespace fftune
