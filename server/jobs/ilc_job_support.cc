#include "server/jobs/ilc_job_support.h"

#include <algorithm>
#include <cmath>

#include "server/jobs/job_support.h"
#include "server/json/ilc_json.h"

namespace fftune::server::ilc_jobs {

Json history_json(const std::vector<IlcIteration>& history) {
  Json h = Json::array();
  for (const auto& it : history) {
    Json j = ilc_iteration_metrics(it);
    j["iteration"] = it.iteration;
    h.push_back(j);
  }
  return h;
}

Json run_history_json(const std::vector<IlcIteration>& history) {
  Json h = Json::array();
  for (const auto& it : history) h.push_back({{"iteration", it.iteration}, {"rms", per_axis(it.rms)}, {"max", per_axis(it.max_abs)}});
  return h;
}

Json segments_json(const std::vector<DetectedSegment>& segments) {
  Json a = Json::array();
  for (const auto& s : segments) {
    a.push_back({{"time_s", s.time_s}, {"start_s", s.start_s}, {"end_s", s.end_s}, {"frequency_hz", s.frequency_hz}, {"axis", s.channels}});
  }
  return a;
}

Signal wvtf_signal(const WignerVille& w, double T, Eigen::Index max_columns) {
  const Eigen::Index N = w.values.cols(), M = w.values.rows();
  const Eigen::Index block = std::max<Eigen::Index>(1, (N + max_columns - 1) / max_columns);
  const Eigen::Index cols = (N + block - 1) / block;
  Eigen::MatrixXd out(cols, M);  // rows: time, cols: frequency
  for (Eigen::Index c = 0; c < cols; ++c) {
    for (Eigen::Index m = 0; m < M; ++m) {
      double best = 0.0;
      for (Eigen::Index k = c * block; k < std::min(N, (c + 1) * block); ++k) {
        if (std::abs(w.values(m, k)) > std::abs(best)) best = w.values(m, k);
      }
      out(c, m) = best;
    }
  }
  return Signal(std::move(out), T * static_cast<double>(block));
}

}  // namespace fftune::server::ilc_jobs
