// libFuzzer target: server::model_from_json (server/json/model_json.h), the parser of every
// model a client sends (an axis's plant, feedback and simulator, a controller), on arbitrary
// bytes. The bytes are parsed as the daemon parses a body (parse_object: nlohmann::json, at most
// 64 levels deep); a body that is not a JSON object is a 400 and ends the run. The object is
// then the model, at the sample time of the dai-double-mass preset and the default InputLimits.
//
// Expected: a StateSpace, or ApiError (the 400/422 the API answers) or core's InvalidArgument
// (a 400 through the router); from the display form (model_to_json, what GET /axes/{id} shows)
// a JSON object or NumericalFailure (to_zpk's check: no reliable factored form; the API's 422).
// A finding: any other exception, a crash, a sanitizer report, a non-finite entry in the
// returned model or in its display form.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/common/error.h"
#include "fuzz/fuzz_support.h"
#include "server/http/problem.h"
#include "server/json/model_json.h"

namespace {

using fftune::StateSpace;
using fftune::fuzz::finding;
using namespace fftune::server;

constexpr double kSampleTimeS = 2e-4;

void check_model(const StateSpace& sys) {
  if (!sys.A().allFinite() || !sys.B().allFinite() || !sys.C().allFinite() || !sys.D().allFinite()) {
    finding("model_from_json returned a model with a non-finite entry");
  }
  if (!sys.time_base().is_discrete() || sys.time_base().sample_time_s() != kSampleTimeS) {
    finding("model_from_json returned a model not at the given sample time");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const InputLimits limits;
  Json model;
  try {
    model = parse_object(std::string(reinterpret_cast<const char*>(data), size));
  } catch (const ApiError&) {
    return 0;  // malformed JSON or not an object: the daemon's 400
  }
  StateSpace sys = StateSpace::gain(Eigen::MatrixXd::Ones(1, 1), fftune::TimeBase::discrete(kSampleTimeS));
  try {
    sys = model_from_json(model, kSampleTimeS, "plant", limits);
  } catch (const ApiError& e) {
    if (e.status() != 400 && e.status() != 422) finding("model_from_json: ApiError with status " + std::to_string(e.status()));
    return 0;
  } catch (const fftune::InvalidArgument&) {
    return 0;
  } catch (...) {
    fftune::fuzz::unexpected_exception("model_from_json");
  }
  check_model(sys);
  try {
    const Json shown = model_to_json(sys);
    if (!fftune::fuzz::all_finite(shown)) finding("model_to_json of an accepted model has a non-finite number: " + shown.dump());
  } catch (const fftune::NumericalFailure&) {
    return 0;  // no reliable factored form: the API's 422 naming the model, before anything is stored
  } catch (...) {
    fftune::fuzz::unexpected_exception("model_to_json of an accepted model");
  }
  return 0;
}
