#include "storage/common/signal_owner.h"

namespace fftune::storage {

const SignalTable& signal_table(SignalOwner owner) noexcept {
  static constexpr SignalTable kReference{"reference_signals", "reference_id", "reference"};
  static constexpr SignalTable kTrial{"trial_signals", "trial_id", "trial"};
  static constexpr SignalTable kJob{"job_signals", "job_id", "job"};
  static constexpr SignalTable kController{"controller_signals", "controller_id", "controller"};
  switch (owner) {
    case SignalOwner::kReference:
      return kReference;
    case SignalOwner::kTrial:
      return kTrial;
    case SignalOwner::kJob:
      return kJob;
    case SignalOwner::kController:
      break;
  }
  return kController;
}

std::string describe_signal(SignalOwner owner, Id owner_id, const std::string& name) {
  return std::string(signal_table(owner).label) + " " + std::to_string(owner_id) + ", signal \"" + name + "\"";
}

std::string describe_ilc_signal(Id session_id, int iteration) {
  return "ILC session " + std::to_string(session_id) + ", signal of iteration " + std::to_string(iteration);
}

}  // namespace fftune::storage
