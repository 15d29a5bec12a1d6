#include "server/json/enum_names.h"

namespace fftune::server::names {

const NameTable<BasisEstimator>& estimators() {
  static const NameTable<BasisEstimator> t{{BasisEstimator::kInstrumentalVariable, "instrumental_variable"},
                                           {BasisEstimator::kLeastSquares, "least_squares"},
                                           {BasisEstimator::kInstrumentalVariable, "iv"},
                                           {BasisEstimator::kLeastSquares, "ls"}};
  return t;
}

const NameTable<MdiStructure>& mdi_structures() {
  static const NameTable<MdiStructure> t{{MdiStructure::kShifted, "shifted"}, {MdiStructure::kLiteral, "literal"}};
  return t;
}

const NameTable<DeltaFSelection>& deltaf_selections() {
  static const NameTable<DeltaFSelection> t{{DeltaFSelection::kMinimum, "minimum"}, {DeltaFSelection::kFirstFlat, "first_flat"}};
  return t;
}

const NameTable<DeltaFInput>& deltaf_inputs() {
  static const NameTable<DeltaFInput> t{{DeltaFInput::kSnap, "snap"}, {DeltaFInput::kAcceleration, "acceleration"}};
  return t;
}

const NameTable<UnstableCandidates>& unstable_candidates() {
  static const NameTable<UnstableCandidates> t{{UnstableCandidates::kExclude, "exclude"}, {UnstableCandidates::kReflectPoles, "reflect"}};
  return t;
}

const NameTable<SearchExcitation>& search_excitations() {
  static const NameTable<SearchExcitation> t{{SearchExcitation::kReference, "reference"}, {SearchExcitation::kStep, "step"}};
  return t;
}

const NameTable<IlcStatus>& ilc_statuses() {
  static const NameTable<IlcStatus> t{{IlcStatus::kWaitingForTrial, "waiting_for_trial"},
                                      {IlcStatus::kConverged, "converged"},
                                      {IlcStatus::kDiverged, "diverged"},
                                      {IlcStatus::kStopped, "stopped"}};
  return t;
}

const NameTable<IlcAlgorithm>& ilc_algorithms() {
  static const NameTable<IlcAlgorithm> t{
      {IlcAlgorithm::kModelInversion, "model_inversion"}, {IlcAlgorithm::kTcInversion, "tc_inversion"}, {IlcAlgorithm::kNoilc, "noilc"}};
  return t;
}

}  // namespace fftune::server::names
