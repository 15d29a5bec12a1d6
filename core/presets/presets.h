#pragma once
/// @file
/// The axes that ship with fftune (DESIGN.md "Presets"): each is a nominal model for design and a
/// virtual stage (the "true" plant with noise) for simulation. The design decisions and the
/// loop figures each achieves are documented in docs/presets.md and checked by
/// tests/core/presets/presets_test.cc.

#include <string>
#include <string_view>
#include <vector>

#include "core/lti/state_space.h"
#include "core/stage/virtual_stage.h"

namespace fftune {

/// A motion axis: models, loop structure and simulator.
struct AxisModel {
  std::string name;
  std::string description;  ///< provenance: the paper, equation and decisions taken
  double sample_time_s;
  StateSpace plant;         ///< nominal plant model (what design uses), inputs → outputs
  StateSpace feedback;      ///< feedback controller, error → control
  FeedforwardStructure structure;
  VirtualStageConfig simulator;  ///< true plant (may differ from the nominal), noise, seed
  std::string input_unit;   ///< unit of the plant input (control signal), e.g. "N" or "V"
  std::string output_unit;  ///< unit of the plant output, e.g. "m" or "rad"
};

/// Seed 000 sec. IV: non-collocated double mass (eq. 9, Table I), τ = 2.5 T by 2nd-order Padé
/// (eq. 11), ZOH at T = 200 µs; feedback = the authors' GcDis176Hz (data/dai/);
/// true plant = nominal.
AxisModel dai_double_mass();
/// Seed 003 eq. 32: the identified piezo nanopositioner at 10 kHz with its NMP zero pair,
/// notch + PI feedback; the true plant differs in gain and resonance.
AxisModel feng_piezo();
/// Seed 003's simulation case: two-mass motion system at 1 kHz (anti-resonance 16.3 Hz,
/// resonance 29.3 Hz), measurement noise σ = 0.002 rad.
AxisModel boeren_two_mass();
/// Seed 002 sec. VI: 3×3 coupled piezo stage (PKM) at 4 kHz with about 40 Hz feedback
/// bandwidth; true plant ≠ nominal so the highest convergent LTI Q bandwidth is finite.
AxisModel bristow_pkm();

/// Names of all presets, in a stable order.
std::vector<std::string> preset_names();
/// The preset of that name. @throws InvalidArgument("preset") naming the known presets.
AxisModel make_preset(std::string_view name);

}  // namespace fftune
