// Peak resident memory of one Riccati NOILC update at N samples (default 100 000), read from
// /proc/self/status (VmHWM) before and after, in a fresh process.
// usage: noilc_memory [N]
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "core/ilc/noilc.h"
#include "core/lti/interconnect.h"
#include "core/presets/presets.h"
#include "core/stage/virtual_stage.h"

namespace {
long vm_hwm_kib() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::atol(line.c_str() + 6);
  }
  return -1;
}
}  // namespace

int main(int argc, char** argv) {
  using namespace fftune;
  const Eigen::Index N = argc > 1 ? std::atol(argv[1]) : 100000;
  const AxisModel axis = dai_double_mass();
  const StateSpace sg = loop_systems(axis.plant, axis.feedback).process_sensitivity;
  const Signal u(100.0 * seeded_normal(N, 1, 1), 2e-4), e(1e-6 * seeded_normal(N, 1, 2), 2e-4);
  const long before = vm_hwm_kib();
  const Signal next = noilc_update(sg, u, e, {1e6, 1e-9, 1e-8});
  const long after = vm_hwm_kib();
  std::printf("N = %ld, %d states: peak RSS %.1f MiB before the update, %.1f MiB after (+%.1f MiB); u[0] = %g\n", static_cast<long>(N),
              sg.states(), before / 1024.0, after / 1024.0, (after - before) / 1024.0, next.samples()(0, 0));
  return 0;
}
