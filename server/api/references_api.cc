#include <charconv>

#include "server/api/api.h"
#include "server/http/problem.h"
#include "server/json/reference_json.h"

namespace fftune::server {
namespace {

storage::ReferenceRecord load(App& app, std::int64_t id, bool signals) {
  auto r = app.repo.get_reference(id, signals);
  if (!r) throw ApiError::not_found("reference " + std::to_string(id) + " does not exist");
  return *r;
}

std::string reference_csv(const storage::ReferenceRecord& rec) {
  const Reference ref = reference_from_record(rec);
  static const char* names[] = {"position", "velocity", "acceleration", "jerk", "snap"};
  std::string out = "t";
  for (int o = 0; o <= 4; ++o) {
    for (Eigen::Index c = 0; c < ref.channels(); ++c) {
      out += std::string(",") + names[o] + (ref.channels() > 1 ? "_" + std::to_string(c) : "");
    }
  }
  out += "\n";
  char buf[32];
  for (Eigen::Index k = 0; k < ref.length(); ++k) {
    auto [p, ec] = std::to_chars(buf, buf + sizeof buf, static_cast<double>(k) * rec.sample_time_s);
    out.append(buf, p);
    for (int o = 0; o <= 4; ++o) {
      for (Eigen::Index c = 0; c < ref.channels(); ++c) {
        out += ',';
        auto [q, ec2] = std::to_chars(buf, buf + sizeof buf, ref.derivative(o).samples()(k, c));
        out.append(buf, q);
      }
    }
    out += '\n';
  }
  return out;
}

}  // namespace

void register_references_api(Router& router, App& app) {
  router.post("/api/v1/references", "create a reference (fourth_order, triangle, star, samples)", [&app](const Request& req) {
    storage::NewReference ref = new_reference_from_json(parse_object(req.body), app.limits);
    ref.created_by = req.user;
    const storage::ReferenceRecord rec = app.repo.create_reference(ref);
    Response r = Response::json(201, dump(reference_to_json(rec)));
    r.headers["Location"] = "/api/v1/references/" + std::to_string(rec.id);
    return r;
  }, BodyLimit::kSignals);

  router.get("/api/v1/references", "list references (filter: kind)", [&app](const Request& req) {
    const auto [limit, offset] = page_params(req);
    storage::ReferenceQuery q;
    q.limit = limit;
    q.offset = offset;
    q.kind = req.query_value("kind");
    const auto page = app.repo.list_references(q);
    Json items = Json::array();
    for (const auto& rec : page.items) items.push_back(reference_to_json(rec));
    return Response::json(200, dump(page_json(items, page.total, limit, offset)));
  });

  router.get("/api/v1/references/{id}", "one reference (metadata)", [&app](const Request& req) {
    return Response::json(200, dump(reference_to_json(load(app, req.path_id("id"), false))));
  });

  router.get("/api/v1/references/{id}/signals", "position … snap of a reference (JSON or CSV by Accept)", [&app](const Request& req) {
    const storage::ReferenceRecord rec = load(app, req.path_id("id"), true);
    if (req.accepts("text/csv")) return Response::text(200, "text/csv", reference_csv(rec));
    return Response::json(200, dump(reference_signals_to_json(rec)));
  });
}

}  // namespace fftune::server
