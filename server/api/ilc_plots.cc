// The plots of the ILC job kinds (q_bandwidth_search, wvtf, ltv_q_tuning); the table of
// job_views.cc says which kind draws which.
#include <algorithm>
#include <cmath>

#include "server/api/job_view_parts.h"
#include "server/api/plot_support.h"
#include "server/http/problem.h"
#include "web/figures/ilc_figures.h"

namespace fftune::server::job_parts {
namespace {

std::vector<DetectedSegment> segments_from(const Json& a) {
  std::vector<DetectedSegment> out;
  for (const auto& s : a) {
    out.push_back({s.at("time_s"), s.value("start_s", s.at("time_s").get<double>()), s.value("end_s", s.at("time_s").get<double>()),
                   s.at("frequency_hz"), s.at("axis").get<std::vector<int>>()});
  }
  return out;
}

}  // namespace

Response bandwidth_search_plot(const JobView& j, const Request& req, const Json& search) {
  std::vector<figures::SearchStepView> views;
  for (const auto& st : search.at("steps")) {
    figures::SearchStepView v{st.at("bandwidth_hz"), st.at("converged"), {}};
    for (const auto& h : st.at("history")) {
      // The RMS of a MIMO step is per output: its Euclidean norm is the one curve.
      const Json& r = h.at("rms");
      double norm = 0.0;
      if (r.is_number()) norm = std::abs(r.get<double>());
      else for (const auto& x : r) norm += x.get<double>() * x.get<double>();
      v.rms.push_back(r.is_number() ? norm : std::sqrt(norm));
    }
    views.push_back(std::move(v));
  }
  return figure_response(req, figures::bandwidth_search_figure(views, search.at("max_convergent_hz").get<double>(), j.output_unit(),
                                                               j.title() + ": Q-bandwidth search", size_of(req, 1000, 550)));
}

Response wvtf_plot(const JobView& j, const Request& req, double lti_hz, double sample_time_s) {
  std::vector<Signal> maps;
  for (int c = 0; c < 16; ++c) {
    auto m = j.app.repo.get_job_signal(j.job.id, "wvtf_" + std::to_string(c));
    if (!m) break;
    maps.push_back(*m);
  }
  return figure_response(req, figures::wvtf_figure(maps, segments_from(j.result.at("alpha_segments")), lti_hz, 0.5 / sample_time_s,
                                                   j.title() + ": Wigner–Ville distribution of the error",
                                                   size_of(req, 1000, 330 * static_cast<int>(std::max<std::size_t>(1, maps.size())))));
}

Response ltv_errors_plot(const JobView& j, const Request& req) {
  return figure_response(req, figures::compare_errors_figure({{"feedback", "feedback", j.signal("feedback_error")}, {"LTI Q (ILC1)", "lti", j.signal("lti_error")},
                                                              {"LTV Q (ILC2)", "ltv", j.signal("ltv_error")}},
                                                             j.output_unit(), j.title() + ": feedback, LTI-Q and LTV-Q ILC", size_of(req, 1000, 900)));
}

Response ltv_profile_plot(const JobView& j, const Request& req) {
  return figure_response(req, figures::profile_figure(j.signal("profile_hz"), j.result.at("lti_bandwidth_hz"), segments_from(j.result.at("alpha_segments")),
                                                      j.title() + ": bandwidth profile Ω(k)", size_of(req, 1000, 450)));
}

Response ltv_contour_plot(const JobView& j, const Request& req) {
  const Signal r = j.signal("reference");
  if (r.channels() < 2) throw ApiError::not_found("contour.png needs a two-axis reference");
  auto output = [&](const char* n) {
    const Signal e = j.signal(n);
    return Signal(Eigen::MatrixXd(r.samples().leftCols(2) - e.samples().leftCols(2)), r.sample_time_s());
  };
  return figure_response(req, figures::contour_figure(r, {{"feedback", "feedback", output("feedback_error")}, {"LTI Q (ILC1)", "lti", output("lti_error")},
                                                          {"LTV Q (ILC2)", "ltv", output("ltv_error")}},
                                                      j.title() + ": X–Y contour", size_of(req, 900, 1100)));
}

}  // namespace fftune::server::job_parts
