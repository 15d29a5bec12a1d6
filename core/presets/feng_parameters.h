#pragma once
/// @file
/// Parameters of the feng-piezo preset (seed 003 eq. 32 and the choices documented in
/// docs/presets.md).

#include "core/lti/zpk.h"

namespace fftune {
namespace feng {

inline constexpr double kSampleTimeS = 1e-4;          ///< 10 kHz, seed 003 "Experimental setup"
inline constexpr double kPrintedGain = 0.011003;      ///< eq. 32
inline constexpr double kSensorMetresPerVolt = 1e-5;  ///< E-509 sensor monitor: 100 um per 10 V
inline constexpr double kResonanceHz = 212.0;         ///< "resonance peak at 212 Hz" (Fig. 13)
inline constexpr double kAntiResonanceHz = 160.0;     ///< "anti-resonance peak at 160 Hz"
// Feedback: PI (integral action below kPiZeroHz) + notch + roll-off.
inline constexpr double kPiGain = 9.0e4;            ///< V/m above the PI zero
inline constexpr double kPiZeroHz = 60.0;
inline constexpr double kNotchZeroRadius = 0.9985;
inline constexpr double kNotchPoleDamping = 1.0;
inline constexpr double kLowPassHz = 110.0;
inline constexpr double kLowPassDamping = 0.7;
// Simulator ("true" plant): gain and resonance mismatch, sensor noise.
inline constexpr double kTrueGainScale = 1.10;
inline constexpr double kTrueResonanceHz = 210.0;
inline constexpr double kTrueAntiResonanceHz = 158.5;
inline constexpr double kNoiseStdM = 1e-9;  ///< 1 nm rms measurement noise (18-bit ADC on 100 um)
/// Input range: seed 003's DAC gives 0 … 10 V (to an amplifier of gain 10); the linear model is
/// taken about mid-range, so ±5 V about the operating point.
inline constexpr double kInputHalfRangeV = 5.0;

}  // namespace feng

/// The plant of eq. 32 as read (see feng_piezo()), output in metres, with its DC gain scaled and
/// its resonance/anti-resonance frequencies moved (1, 212, 160 give the nominal model).
Zpk feng_plant_zpk(double gain_scale, double resonance_hz, double anti_resonance_hz);
/// The feedback controller (V per m of error).
Zpk feng_feedback_zpk();

}  // namespace fftune
