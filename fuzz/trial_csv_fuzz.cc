// libFuzzer target: server::trial_from_csv (server/json/trial_json.h), the parser of the CSV
// trial uploads (POST /axes/{id}/trials with text/csv), on arbitrary bytes. Each input is read
// against three axes as the daemon would hold them: a single-channel one (dai-double-mass), the
// same with a three-sample reference (?reference_id=), and a multichannel one (bristow-pkm, as
// e_0, e_1, …).
//
// Expected: a trial, or ApiError 400. A finding: any other exception, a crash, a sanitizer
// report, or an accepted trial whose signals have other lengths or channel counts than the
// axis needs, a non-finite sample, or non-finite metrics.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/presets/presets.h"
#include "fuzz/fuzz_support.h"
#include "server/http/problem.h"
#include "server/json/trial_json.h"

namespace {

using fftune::fuzz::finding;
using namespace fftune;
using namespace fftune::server;

struct Axis {
  storage::AxisRecord record;
  AxisModel model;
};

Axis make_axis(const std::string& preset) {
  Axis a{{}, make_preset(preset)};
  a.record.id = 1;
  a.record.name = preset;
  a.record.preset = preset;
  a.record.sample_time_s = a.model.sample_time_s;
  a.record.inputs = a.model.plant.inputs();
  a.record.outputs = a.model.plant.outputs();
  a.record.structure = a.model.structure == FeedforwardStructure::kParallel ? "parallel" : "serial";
  return a;
}

/// A stored reference of three samples at the axis's sample time, with its position signal.
storage::ReferenceRecord make_reference(const Axis& axis) {
  storage::ReferenceRecord r;
  r.id = 7;
  r.name = "three samples";
  r.kind = "samples";
  r.sample_time_s = axis.record.sample_time_s;
  r.length = 3;
  r.channels = 1;
  Eigen::MatrixXd position(3, 1);
  position << 0.0, 1e-6, 2e-6;
  r.signals.push_back({"position", Signal(position, r.sample_time_s)});
  return r;
}

void check_trial(const storage::NewTrial& t, const TrialContext& c) {
  if (t.length <= 0) finding("an accepted CSV trial has length " + std::to_string(t.length));
  if (c.reference && t.length != c.reference->length) finding("an accepted CSV trial differs in length from its reference");
  bool has_e = false;
  for (const auto& s : t.signals) {
    has_e = has_e || s.name == "e";
    if (s.signal.length() != t.length) finding("signal " + s.name + " of an accepted CSV trial has another length");
    if (s.signal.channels() != expected_channels(s.name, c)) finding("signal " + s.name + " has the wrong channel count");
    if (!s.signal.samples().allFinite()) finding("signal " + s.name + " of an accepted CSV trial is not finite");
  }
  if (!has_e) finding("an accepted CSV trial has no e");
  if (!fftune::fuzz::all_finite(Json::parse(t.metrics_json))) finding("non-finite metrics: " + t.metrics_json);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const InputLimits limits;
  static const Axis siso = make_axis("dai-double-mass");
  static const Axis mimo = make_axis("bristow-pkm");
  static const storage::ReferenceRecord reference = make_reference(siso);
  const std::string csv(reinterpret_cast<const char*>(data), size);
  const TrialContext contexts[] = {{siso.record, siso.model, nullptr, limits},
                                   {siso.record, siso.model, &reference, limits},
                                   {mimo.record, mimo.model, nullptr, limits}};
  for (const TrialContext& c : contexts) {
    try {
      check_trial(trial_from_csv(csv, c), c);
    } catch (const ApiError& e) {
      if (e.status() != 400) finding("trial_from_csv: ApiError with status " + std::to_string(e.status()));
    } catch (...) {
      fftune::fuzz::unexpected_exception("trial_from_csv");
    }
  }
  return 0;
}
