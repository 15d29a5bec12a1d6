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

// fuzz_router: "HEAD /repPos/traUT xes/3" was answered 404 with a problem body. A space is not
// canonical now (400), and that refusal has no body for HEAD either.
TEST(Router, HeadOfAnUnknownPathIsA404WithoutBody) {
  const Response r = api_like_router().dispatch(request("HEAD", "/repPos/traUTxes/3"));
  EXPECT_EQ(r.status, 404);
  EXPECT_EQ(r.body, "");
  const Response spaced = api_like_router().dispatch(request("HEAD", "/repPos/traUT xes/3"));
  EXPECT_EQ(spaced.status, 400);
  EXPECT_EQ(spaced.body, "");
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
  const Response r = api_like_router().dispatch(request("GET", "/repPos/traUTxes/3"));
  EXPECT_EQ(r.status, 404);
  EXPECT_NE(r.body.find("no endpoint /repPos/traUTxes/3"), std::string::npos) << r.body;
}

// Spellings a client, proxy or browser would resolve to another path, each with why it is refused.
TEST(CanonicalPath, RefusesEverySpellingThatResolvesElsewhereAndNamesWhy) {
  const std::vector<std::pair<std::string, std::string>> refused = {
      {"", "does not start with /"},
      {"api/v1/axes", "does not start with /"},
      {"//api/v1/tokens", "empty segment"},
      {"/api//v1/tokens", "empty segment"},
      {"/api/v1//tokens", "empty segment"},
      {"/api/v1/tokens/", "empty segment"},
      {"/api/./v1/tokens", ". segment"},
      {"/api/v1/axes/../tokens", ".. segment"},
      {"/api/v1/axes/%2e%2e/tokens", ".. segment"},
      {"/api/v1/axes/%2E/tokens", ". segment"},
      {"/api/v1%2Ftokens", "encoded /"},
      {"/api/v1%2ftokens", "encoded /"},
      {"/api/v1%5Ctokens", "encoded \\"},
      {"/api\\v1/tokens", "a \\"},
      {"/api/v1/axes/1%00", "control character (%00)"},
      {"/login%09", "control character (%09)"},
      {"/api/v1/axes/%", "% not followed by two hex digits"},
      {"/api/v1/axes/%4", "% not followed by two hex digits"},
      {"/api/v1/axes/%zz", "% not followed by two hex digits"},
      {"/reports/%FF", "not valid UTF-8"},
      {"/reports/%C0%AF", "not valid UTF-8"},  // an overlong '/'
      {"/a b", "control character or space"},
  };
  for (const auto& [path, why] : refused) {
    const auto reason = non_canonical_path(path);
    ASSERT_TRUE(reason.has_value()) << path;
    EXPECT_NE(reason->find(why), std::string::npos) << path << ": " << *reason;
  }
  for (const std::string path : {"/", "/api/v1/axes", "/api/v1/axes/12/plots/error", "/%61pi/v1/axes", "/reports/caf%C3%A9", "/a.b/..c/...",
                                 "/api/v1/references/%2B1"}) {
    EXPECT_FALSE(non_canonical_path(path).has_value()) << path << ": " << non_canonical_path(path).value_or("");
  }
}

TEST(Router, ARouteIsMatchedOnTheDecodedPathAndTheGuardSeesThatRoute) {
  Router r;
  std::vector<std::string> guarded;
  r.get("/api/v1/tokens", "tokens", [](const Request&) { return Response::json(200, "{}"); });
  r.get("/api/v1/axes/{id}", "one axis", [](const Request&) { return Response::json(200, "{}"); });
  r.set_guard([&guarded](Request&, const Route& route) -> std::optional<Response> {
    guarded.push_back(route.pattern);
    return std::nullopt;
  });
  Request q = request("GET", "/api/v1/tokens");
  q.raw_path = "/%61pi/v1/tokens";
  EXPECT_EQ(r.dispatch(q).status, 200);
  Request spelt = request("GET", "/api/v1/tokens");
  spelt.raw_path = "/api/v1//tokens";  // as a transport that dropped the empty segment would hand it on
  EXPECT_EQ(r.dispatch(spelt).status, 400);
  EXPECT_EQ(guarded, std::vector<std::string>{"/api/v1/tokens"});
}

TEST(Router, HeadAnswersCarryTheContentLengthOfTheGetAnswer) {
  Router r;
  r.get("/api/v1/health", "health", [](const Request&) { return Response::json(200, R"({"status":"ok"})"); });
  const Response head = r.dispatch(request("HEAD", "/api/v1/health"));
  EXPECT_EQ(head.status, 200);
  EXPECT_EQ(head.body, "");
  EXPECT_EQ(head.headers.at("Content-Length"), "15");
}

TEST(Router, APatternThatIsNotCanonicalIsAProgrammingError) {
  Router r;
  const auto ok = [](const Request&) { return Response::json(200, "{}"); };
  EXPECT_THROW(r.get("/api/v1//axes", "x", ok), std::logic_error);
  EXPECT_THROW(r.get("/api/v1/axes/", "x", ok), std::logic_error);
}

}  // namespace
}  // namespace fftune::server
