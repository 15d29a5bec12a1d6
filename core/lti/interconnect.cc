#include "core/lti/interconnect.h"

#include <Eigen/LU>

#include "core/common/error.h"
#include "core/common/format.h"

namespace fftune {

StateSpace series(const StateSpace& first, const StateSpace& second) {
  require_same_time_base(first.time_base(), second.time_base(), "second");
  FFTUNE_CHECK_ARG(second.inputs() == first.outputs(), "second",
                   "has " + std::to_string(second.inputs()) + " inputs but the first system has " +
                       std::to_string(first.outputs()) + " outputs");
  const int n1 = first.states();
  const int n2 = second.states();
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n1 + n2, n1 + n2);
  A.topLeftCorner(n1, n1) = first.A();
  A.bottomLeftCorner(n2, n1) = second.B() * first.C();
  A.bottomRightCorner(n2, n2) = second.A();
  Eigen::MatrixXd B(n1 + n2, first.inputs());
  B.topRows(n1) = first.B();
  B.bottomRows(n2) = second.B() * first.D();
  Eigen::MatrixXd C(second.outputs(), n1 + n2);
  C.leftCols(n1) = second.D() * first.C();
  C.rightCols(n2) = second.C();
  return StateSpace(A, B, C, second.D() * first.D(), first.time_base());
}

StateSpace parallel(const StateSpace& a, const StateSpace& b) {
  require_same_time_base(a.time_base(), b.time_base(), "b");
  FFTUNE_CHECK_ARG(a.inputs() == b.inputs() && a.outputs() == b.outputs(), "b",
                   "dimensions " + format_shape(b.outputs(), b.inputs()) + " differ from " +
                       format_shape(a.outputs(), a.inputs()));
  const int n1 = a.states();
  const int n2 = b.states();
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n1 + n2, n1 + n2);
  A.topLeftCorner(n1, n1) = a.A();
  A.bottomRightCorner(n2, n2) = b.A();
  Eigen::MatrixXd B(n1 + n2, a.inputs());
  B << a.B(), b.B();
  Eigen::MatrixXd C(a.outputs(), n1 + n2);
  C << a.C(), b.C();
  return StateSpace(A, B, C, a.D() + b.D(), a.time_base());
}

StateSpace feedback(const StateSpace& plant, const StateSpace& controller, int sign) {
  FFTUNE_CHECK_ARG(sign == -1 || sign == 1, "sign", "must be -1 or +1");
  require_same_time_base(plant.time_base(), controller.time_base(), "feedback");
  FFTUNE_CHECK_ARG(controller.inputs() == plant.outputs() && controller.outputs() == plant.inputs(), "feedback",
                   "controller is " + format_shape(controller.outputs(), controller.inputs()) +
                       " but the plant needs " + format_shape(plant.inputs(), plant.outputs()));
  const double s = sign;
  const int n1 = plant.states();
  const int n2 = controller.states();
  const int p = plant.outputs();
  // y = C1 x1 + D1 (u + s (C2 x2 + D2 y))  ⇒  (I − s D1 D2) y = C1 x1 + s D1 C2 x2 + D1 u.
  const Eigen::MatrixXd M = Eigen::MatrixXd::Identity(p, p) - s * plant.D() * controller.D();
  Eigen::FullPivLU<Eigen::MatrixXd> lu(M);
  FFTUNE_CHECK_ARG(lu.isInvertible() && lu.rcond() > 1e-12, "feedback",
                   "algebraic loop is ill-posed: I - sign*D_plant*D_controller is singular");
  const Eigen::MatrixXd E = lu.inverse();  // (I − s D1 D2)^{-1}
  const Eigen::MatrixXd Cy1 = E * plant.C();
  const Eigen::MatrixXd Cy2 = s * E * plant.D() * controller.C();
  const Eigen::MatrixXd Dy = E * plant.D();
  // u1 = u + s (C2 x2 + D2 y)
  const Eigen::MatrixXd Cu1 = s * controller.D() * Cy1;
  const Eigen::MatrixXd Cu2 = s * (controller.C() + controller.D() * Cy2);
  const Eigen::MatrixXd Du = Eigen::MatrixXd::Identity(plant.inputs(), plant.inputs()) + s * controller.D() * Dy;
  Eigen::MatrixXd A(n1 + n2, n1 + n2);
  A.topLeftCorner(n1, n1) = plant.A() + plant.B() * Cu1;
  A.topRightCorner(n1, n2) = plant.B() * Cu2;
  A.bottomLeftCorner(n2, n1) = controller.B() * Cy1;
  A.bottomRightCorner(n2, n2) = controller.A() + controller.B() * Cy2;
  Eigen::MatrixXd B(n1 + n2, plant.inputs());
  B.topRows(n1) = plant.B() * Du;
  B.bottomRows(n2) = controller.B() * Dy;
  Eigen::MatrixXd C(p, n1 + n2);
  C << Cy1, Cy2;
  return StateSpace(A, B, C, Dy, plant.time_base());
}

StateSpace append(const std::vector<StateSpace>& systems) {
  FFTUNE_CHECK_ARG(!systems.empty(), "systems", "needs at least one system");
  int n = 0, m = 0, p = 0;
  for (const auto& s : systems) {
    require_same_time_base(systems.front().time_base(), s.time_base(), "systems");
    n += s.states();
    m += s.inputs();
    p += s.outputs();
  }
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n), B = Eigen::MatrixXd::Zero(n, m);
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(p, n), D = Eigen::MatrixXd::Zero(p, m);
  int i = 0, j = 0, k = 0;
  for (const auto& s : systems) {
    A.block(i, i, s.states(), s.states()) = s.A();
    B.block(i, j, s.states(), s.inputs()) = s.B();
    C.block(k, i, s.outputs(), s.states()) = s.C();
    D.block(k, j, s.outputs(), s.inputs()) = s.D();
    i += s.states();
    j += s.inputs();
    k += s.outputs();
  }
  return StateSpace(A, B, C, D, systems.front().time_base());
}

StateSpace similarity_transform(const StateSpace& sys, const Eigen::Ref<const Eigen::MatrixXd>& T) {
  FFTUNE_CHECK_ARG(T.rows() == sys.states() && T.cols() == sys.states(), "T",
                   "must be " + format_shape(sys.states(), sys.states()));
  Eigen::PartialPivLU<Eigen::MatrixXd> lu(T);
  FFTUNE_CHECK_ARG(std::abs(lu.determinant()) > 0.0 && lu.rcond() > 1e-14, "T", "is singular");
  return StateSpace(lu.solve(sys.A() * T), lu.solve(sys.B()), sys.C() * T, sys.D(), sys.time_base());
}

LoopSystems loop_systems(const StateSpace& plant, const StateSpace& controller) {
  const StateSpace loop = series(controller, plant);
  const int p = plant.outputs();
  const StateSpace identity = StateSpace::gain(Eigen::MatrixXd::Identity(p, p), plant.time_base());
  return LoopSystems{
      loop,
      feedback(identity, loop),
      feedback(loop, identity),
      feedback(plant, controller),
  };
}

}  // namespace fftune
