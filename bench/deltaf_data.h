#pragma once
// The data of the ΔF benchmarks (deltaf_bench, deltaf_peer): the seed-000 pipeline on
// dai-double-mass — Tc-inversion ILC (6 iterations) on trajectory one with a 0.103 s dwell
// (N = 1250 samples), acc/jerk/snap fitted to it, ILC again on top of that basis; the residual
// ILC signal is the target, the planned snap the input. tiled() repeats that move to N = 1250 · k.
#include "core/ff/basis.h"
#include "core/ff/least_squares.h"
#include "core/ilc/learner.h"
#include "core/presets/presets.h"
#include "core/stage/virtual_stage.h"
#include "core/trajectory/fourth_order.h"

namespace fftune::bench {

constexpr double kT = 2e-4;

struct Data {
  Signal target = Signal::zeros(0, 1, kT);
  Signal snap = Signal::zeros(0, 1, kT);
};

inline const Data& residual() {
  static const Data data = [] {
    const AxisModel axis = dai_double_mass();
    const Reference r = plan_fourth_order({0.06, 0.6, 30.0, 2000.0, 6e6, 0.01, 0.103}, kT).reference;
    IlcSettings s;
    s.algorithm = IlcAlgorithm::kTcInversion;
    s.max_iterations = 6;
    s.convergence_tolerance = 1e-4;
    VirtualStage stage(axis.simulator);
    IlcLearner first(axis, r, s);
    run_ilc(first, stage, 6);
    const Eigen::MatrixXd Phi = basis_regressor(r, BasisSpec{}, 0);
    const LeastSquaresFit fit = least_squares(Phi, first.learned().channel(0), {"acceleration", "jerk", "snap"}, "reference");
    IlcLearner second(axis, r, s, Signal(Phi * fit.coefficients, kT));
    run_ilc(second, stage, 6);
    return Data{second.learned(), r.snap};
  }();
  return data;
}

inline Data tiled(Eigen::Index copies) {
  const Data& one = residual();
  const Eigen::Index n = one.target.length();
  Eigen::VectorXd t(n * copies), x(n * copies);
  for (Eigen::Index k = 0; k < copies; ++k) {
    t.segment(k * n, n) = one.target.channel(0);
    x.segment(k * n, n) = one.snap.channel(0);
  }
  return Data{Signal(t, kT), Signal(x, kT)};
}

}  // namespace fftune::bench
