#pragma once
/// @file
/// The sections and plots the job-view table (job_views.cc) puts together per kind. Each reads
/// what its kind's result holds (the result schemas of server/jobs/*_job_schemas.cc); the table
/// says which kind gets which, and with what.
#include <string>

#include "server/api/job_views.h"

namespace fftune::server::job_parts {

// --- report sections (ff_reports.cc) ---------------------------------------------------------
void pipeline_sections(const JobView& job, report::DocumentView& page);
void ff_fit_sections(const JobView& job, report::DocumentView& page);
void deltaf_search_sections(const JobView& job, report::DocumentView& page);
void evaluate_sections(const JobView& job, report::DocumentView& page);
/// iv_tuning, mdi_ilc and tuning_run: `mdi` names the method in the section's title.
void tuning_sections(const JobView& job, report::DocumentView& page, bool mdi);
void compare_sections(const JobView& job, report::DocumentView& page);

// --- report sections (ilc_reports.cc) --------------------------------------------------------
void q_bandwidth_search_sections(const JobView& job, report::DocumentView& page);
void wvtf_sections(const JobView& job, report::DocumentView& page);
void ltv_q_tuning_sections(const JobView& job, report::DocumentView& page);
/// ilc_run and noilc: the session link and its learning history.
void ilc_learning_sections(const JobView& job, report::DocumentView& page);

// --- plots (ff_plots.cc) ---------------------------------------------------------------------
/// The acc/jerk/snap fit against the ILC signal (signals ilc_signal, basis_fit).
Response basis_fit_plot(const JobView& job, const Request& req);
/// Fit error against d; `search` is the ΔF search's result object.
Response deltaf_per_d_plot(const JobView& job, const Request& req, const Json& search);
/// ΔF's output (signal deltaf_output) against the signal it was fitted to.
Response deltaf_fit_plot(const JobView& job, const Request& req, const std::string& target_signal);
/// The pipeline's error per stage on ?reference= (an index into reference_ids), or its cumulative
/// power spectrum.
Response stage_errors_plot(const JobView& job, const Request& req, bool spectrum);
/// The stored controllers of the result (controller_id or controller_ids) against the plant inverse.
Response bode_plot(const JobView& job, const Request& req);
/// RMS and max per task of result.history, in `method`'s colour.
Response history_plot(const JobView& job, const Request& req, const std::string& method);
/// compare: RMS and max per iteration of every method.
Response compare_iterations_plot(const JobView& job, const Request& req);
/// The stored error_* and final_error signals; `per_method`: each error_<method> in its method's
/// colour (compare), else in the basis colour; final_error in `final_method`'s.
Response stored_errors_plot(const JobView& job, const Request& req, bool per_method, const std::string& final_method);

// --- plots (ilc_plots.cc) --------------------------------------------------------------------
/// The Q-bandwidth search; `search` holds steps and max_convergent_hz.
Response bandwidth_search_plot(const JobView& job, const Request& req, const Json& search);
/// The Wigner–Ville maps (signals wvtf_<c>) with the α-segments, the LTI bandwidth `lti_hz`
/// marked; `sample_time_s` gives the Nyquist frequency.
Response wvtf_plot(const JobView& job, const Request& req, double lti_hz, double sample_time_s);
/// ltv_q_tuning: feedback, LTI-Q and LTV-Q errors.
Response ltv_errors_plot(const JobView& job, const Request& req);
/// ltv_q_tuning: the bandwidth profile Ω(k).
Response ltv_profile_plot(const JobView& job, const Request& req);
/// ltv_q_tuning: the X–Y contour of the three.
Response ltv_contour_plot(const JobView& job, const Request& req);

}  // namespace fftune::server::job_parts
