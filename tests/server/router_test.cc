// Router (server/http/router.h) on its own, without a daemon: the cases fuzz_router found
// (fuzz/router_fuzz.cc, docs/reliability.md "Fuzzing"), each with the input it found.
#include "server/http/router.h"

#include <gtest/gtest.h>

namespace fftune::server {
namespace {

Router api_like_router() {
  Router r;
  const auto ok = [](const Request&) { return Response::json(200, "{}"); };
  r.get("/api/v1/axes/{id}", "one axis", ok);
  r.del("/api/v1/axes/{id}", "delete", ok);
  r.get("/reports/axes/{id}", "report", ok);
  return r;
}

Request request(std::string method, std::string path) {
  Request q;
  q.method = std::move(method);
  q.path = std::move(path);
  return q;
}

// fuzz_router: "HEAD /repPos/traUT xes/3" was answered 404 with a problem body.
TEST(Router, HeadOfAnUnknownPathIsA404WithoutBody) {
  const Response r = api_like_router().dispatch(request("HEAD", "/repPos/traUT xes/3"));
  EXPECT_EQ(r.status, 404);
  EXPECT_EQ(r.body, "");
}

TEST(Router, HeadOnAPathWithoutGetIsA405WithoutBodyThatListsTheMethods) {
  Router r;
  r.post("/api/v1/jobs/{id}/cancel", "cancel", [](const Request&) { return Response::json(200, "{}"); });
  const Response answer = r.dispatch(request("HEAD", "/api/v1/jobs/3/cancel"));
  EXPECT_EQ(answer.status, 405);
  EXPECT_EQ(answer.body, "");
  EXPECT_EQ(answer.headers.at("Allow"), "POST");
}

TEST(Router, GetOfAnUnknownPathKeepsItsProblemBody) {
  const Response r = api_like_router().dispatch(request("GET", "/repPos/traUT xes/3"));
  EXPECT_EQ(r.status, 404);
  EXPECT_NE(r.body.find("no endpoint /repPos/traUT xes/3"), std::string::npos) << r.body;
}

}  // namespace
}  // namespace fftune::server
