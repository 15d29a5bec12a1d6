#include "server/app/issued_feedforward.h"

#include <openssl/evp.h>

#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <vector>

#include "core/common/format.h"
#include "server/http/problem.h"

namespace fftune::server {
namespace {

std::string sha256_hex(const Signal& u) {
  static_assert(std::endian::native == std::endian::little, "the digest is of little-endian float64");
  const Eigen::MatrixXd& m = u.samples();  // column-major: channel after channel
  std::array<unsigned char, EVP_MAX_MD_SIZE> digest{};
  unsigned int length = 0;
  EVP_MD_CTX* ctx = EVP_MD_CTX_new();
  const bool ok = ctx != nullptr && EVP_DigestInit_ex(ctx, EVP_sha256(), nullptr) == 1 &&
                  EVP_DigestUpdate(ctx, m.data(), static_cast<std::size_t>(m.size()) * sizeof(double)) == 1 &&
                  EVP_DigestFinal_ex(ctx, digest.data(), &length) == 1;
  EVP_MD_CTX_free(ctx);
  if (!ok) throw std::runtime_error("SHA-256 of the feedforward failed");
  static constexpr char kHex[] = "0123456789abcdef";
  std::string hex;
  for (unsigned int i = 0; i < length; ++i) {
    hex.push_back(kHex[digest[i] >> 4]);
    hex.push_back(kHex[digest[i] & 15]);
  }
  return hex;
}

}  // namespace

IssuedFeedforward issued_ilc(std::int64_t session, int iteration, const Signal& u) {
  return {"ilc-" + std::to_string(session) + "-" + std::to_string(iteration), sha256_hex(u)};
}

IssuedFeedforward issued_tuning(std::int64_t session, int iteration, std::int64_t reference, const Signal& u) {
  return {"tuning-" + std::to_string(session) + "-" + std::to_string(iteration) + "-" + std::to_string(reference), sha256_hex(u)};
}

AppliedClaim applied_claim(const Request& req, bool json_body, const Json& body) {
  AppliedClaim claim;
  if (json_body) {
    claim.feedforward_id = optional_string(body, "feedforward_id", "", 200);
    claim.accept_mismatch = optional_bool(body, "accept_mismatch", "").value_or(false);
    return claim;
  }
  claim.feedforward_id = req.query_value("feedforward_id");
  if (const auto a = req.query_value("accept_mismatch")) {
    if (*a != "true" && *a != "false") throw ApiError::bad_request("must be true or false", "accept_mismatch");
    claim.accept_mismatch = *a == "true";
  }
  return claim;
}

Json AppliedCheck::applied_json(const IssuedFeedforward& issued) const {
  Json j = {{"feedforward_id", issued.id}, {"digest", issued.digest}};
  if (mismatch) {
    j["u_ff_mismatch"] = max_deviation;
    j["warning"] = warning;
  }
  return j;
}

AppliedCheck check_applied(const AppliedClaim& claim, const Signal& issued_u, const IssuedFeedforward& issued) {
  AppliedCheck out;
  if (!claim.u_ff && !claim.feedforward_id) {
    throw ApiError::bad_request("say what the rig applied: upload signals.u_ff, or give feedforward_id \"" + issued.id +
                                    "\" (GET …/feedforward answers it) if it applied exactly that",
                                "u_ff");
  }
  if (claim.feedforward_id && *claim.feedforward_id != issued.id) {
    const std::string why = "feedforward_id \"" + claim.feedforward_id->substr(0, 80) + "\" is not what this session issued for this trial (\"" +
                            issued.id + "\")";
    if (!claim.accept_mismatch) throw ApiError(409, "Conflict", why + "; fetch the feedforward again, or send accept_mismatch: true", "feedforward_id");
    out.mismatch = true;
    out.warning = why;
  }
  if (claim.u_ff) {
    const Eigen::MatrixXd& a = claim.u_ff->samples();
    const Eigen::MatrixXd& b = issued_u.samples();
    if (a.rows() != b.rows() || a.cols() != b.cols()) {
      throw ApiError::bad_request("has " + std::to_string(a.rows()) + " × " + std::to_string(a.cols()) + " samples; the issued feedforward " +
                                      std::to_string(b.rows()) + " × " + std::to_string(b.cols()),
                                  "signals.u_ff");
    }
    const double peak = b.size() ? b.cwiseAbs().maxCoeff() : 0.0;
    out.max_deviation = a.size() ? (a - b).cwiseAbs().maxCoeff() : 0.0;
    const double allowed = kAppliedFeedforwardTolerance * peak + 1e-12;
    if (!(out.max_deviation <= allowed)) {
      const std::string why = "the u_ff applied differs from the one issued (" + issued.id + ") by up to " + format_number(out.max_deviation) +
                              ", more than " + format_number(kAppliedFeedforwardTolerance * 100) + " % of its peak " + format_number(peak);
      if (!claim.accept_mismatch) {
        throw ApiError(409, "Conflict", why + "; run the issued feedforward, or send accept_mismatch: true to store the trial anyway", "signals.u_ff");
      }
      out.mismatch = true;
      out.warning = out.warning.empty() ? why : out.warning + "; " + why;
    }
  }
  if (out.mismatch) out.warning += " (stored as accept_mismatch asked; convergence is not declared from this trial)";
  return out;
}

AppliedCheck check_and_record_applied(storage::NewTrial& trial, AppliedClaim claim, const Signal& issued_u, const IssuedFeedforward& issued) {
  for (const auto& sig : trial.signals) {
    if (sig.name == "u_ff") claim.u_ff = sig.signal;
  }
  const AppliedCheck check = check_applied(claim, issued_u, issued);
  Json applied = Json::parse(trial.applied_json.empty() ? "{}" : trial.applied_json);
  applied.update(check.applied_json(issued));
  trial.applied_json = dump(applied);
  return check;
}

}  // namespace fftune::server
