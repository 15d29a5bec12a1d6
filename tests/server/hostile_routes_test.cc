// The role guard against every route the router has, every credential and every spelling of its
// path (issue 19: "GET /api/v1//tokens" with a read token listed every token, "POST
// //api/v1/tokens" with a write token minted an admin). The route table is the daemon's own:
// register_all() on an in-process Router. Each (route, credential, spelling) is sent byte for
// byte over a socket to a real `fftuned serve --auth on`, and the answer is checked against a
// rule written here independently of server/auth: GET → read, POST/PATCH → write, DELETE and
// everything under /api/v1/tokens → admin, the public routes public; a non-canonical spelling
// is a 400 whoever asks. Then: no GET a read token can make changes anything stored.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cstdio>
#include <set>

#include "server/api/api.h"
#include "server/http/router.h"
#include "storage/repository.h"
#include "tests/server/daemon_fixture.h"
#include "tests/server/raw_http.h"

namespace fftune::testing {
namespace {

struct RouteKey {
  std::string method, pattern;
};

/// The daemon's routes, as register_all() adds them (no daemon needed to list them).
const std::vector<RouteKey>& route_table() {
  static const std::vector<RouteKey> routes = [] {
    char tmpl[] = "/tmp/fftune-routes-XXXXXX";
    const std::string dir = mkdtemp(tmpl);
    std::vector<RouteKey> out;
    {
      auto repo = storage::open_repository("sqlite:" + dir + "/routes.db");
      server::App app{*repo, server::InputLimits{}, "test", {}};
      server::Router router;
      server::register_all(router, app);
      for (const auto& r : router.routes()) out.push_back({r.method, r.pattern});
    }
    std::system(("rm -rf '" + dir + "'").c_str());
    return out;
  }();
  return routes;
}

/// The role a route needs, by the rule of docs/api.md (written here, not read from server/auth).
int needed_role(const RouteKey& r) {  // 0 read, 1 write, 2 admin
  if (r.pattern == "/api/v1/tokens" || r.pattern.rfind("/api/v1/tokens/", 0) == 0) return 2;
  if (r.method == "GET") return 0;
  if (r.method == "DELETE") return 2;
  return 1;
}

bool public_route(const RouteKey& r) {
  static const std::set<std::pair<std::string, std::string>> kPublic = {
      {"GET", "/api/v1/health"}, {"GET", "/openapi.json"}, {"GET", "/api/v1/openapi.json"},
      {"GET", "/login"},         {"POST", "/login"},       {"POST", "/logout"}};
  return kPublic.count({r.method, r.pattern}) != 0;
}

/// The pattern with its parameters filled so that no handler finds anything to change.
std::string instantiate(const std::string& pattern) {
  std::string out;
  for (const std::string& seg : server::split_path(pattern)) {
    out += "/";
    if (seg == "{id}") out += "987654321";
    else if (seg == "{name}") out += "error";
    else if (seg == "{key_id}") out += "000000000000";
    else if (seg.front() == '{') out += "nothing";
    else out += seg;
  }
  return out.empty() ? "/" : out;
}

struct Spelling {
  std::string name;
  std::string path;
  bool canonical;  ///< the same route as the plain path (else the daemon must answer 400)
};

std::vector<Spelling> spellings(const std::string& path) {
  const std::vector<std::string> seg = server::split_path(path);
  auto join = [](const std::vector<std::string>& parts) {
    std::string out;
    for (const auto& p : parts) out += "/" + p;
    return out.empty() ? "/" : out;
  };
  std::vector<Spelling> out = {{"plain", path, true}};
  if (!seg.empty()) {
    std::vector<std::string> encoded = seg;
    char hex[4];
    std::snprintf(hex, sizeof hex, "%%%02X", static_cast<unsigned char>(encoded[0][0]));
    encoded[0] = hex + encoded[0].substr(1);  // a percent-encoded letter: the same path once decoded
    out.push_back({"encoded letter", join(encoded), true});
  }
  out.push_back({"leading //", "/" + path, false});
  out.push_back({"trailing /", path == "/" ? "//" : path + "/", false});
  out.push_back({"/./", seg.empty() ? "/./" : "/" + seg[0] + "/." + path.substr(1 + seg[0].size()), false});
  out.push_back({"/../", seg.empty() ? "/x/../" : "/" + seg[0] + "/x/.." + path.substr(1 + seg[0].size()), false});
  out.push_back({"%2e%2e", seg.empty() ? "/%2e%2e/" : "/" + seg[0] + "/%2e%2e" + path, false});
  if (seg.size() >= 2) {
    out.push_back({"middle //", "/" + seg[0] + "/" + path.substr(seg[0].size() + 1), false});
    out.push_back({"%2F", "/" + seg[0] + "%2F" + path.substr(seg[0].size() + 2), false});
  }
  return out;
}

class HostileRoutes : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    char tmpl[] = "/tmp/fftune-hostile-routes-XXXXXX";
    dir_ = new std::string(mkdtemp(tmpl));
    const std::string storage = "sqlite:" + *dir_ + "/fftune.db";
    auto create = [&](const std::string& user, const std::string& role) { return create_token(storage, user, role); };
    tokens_ = new std::map<std::string, std::string>();
    (*tokens_)["read"] = create("reader", "read");
    (*tokens_)["write"] = create("writer", "write");
    (*tokens_)["admin"] = create("root", "admin");
    const std::string revoked = create("gone", "admin");
    const auto [status, out] = run_command(std::string(FFTUNED_BINARY) + " token revoke " + revoked.substr(7, 12) + " --storage " + storage);
    EXPECT_EQ(status, 0) << out;
    (*tokens_)["revoked admin"] = revoked;
    std::string bogus = (*tokens_)["admin"];
    bogus.back() = bogus.back() == '0' ? '1' : '0';
    (*tokens_)["bogus"] = bogus;
    daemon_ = new Daemon("--auth on --max-connections-per-peer 0", *dir_);
  }
  static void TearDownTestSuite() {
    delete daemon_;
    std::system(("rm -rf '" + *dir_ + "'").c_str());
    delete dir_;
    delete tokens_;
  }

  static RawResponse send(const std::string& method, const std::string& target, const std::string& credential) {
    std::string request = method + " " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n";
    if (credential != "none") request += "Authorization: Bearer " + tokens_->at(credential) + "\r\n";
    if (method == "POST" || method == "PATCH") {
      request += "Content-Type: application/json\r\nContent-Length: 2\r\n\r\n{}";
    } else {
      request += "\r\n";
    }
    return raw_exchange(daemon_->port(), request, 30.0);
  }

  /// The guard said no: 403, a 401 with its WWW-Authenticate, or a browser's GET of a page sent
  /// to the login form (POST /logout's own 303 is its answer, not a refusal).
  static bool refused_by_guard(const std::string& method, const RawResponse& r) {
    if (r.status == 403) return true;
    if (r.status == 401 && r.headers.count("www-authenticate")) return true;
    if (r.status == 303 && method == "GET") {
      const auto it = r.headers.find("location");
      return it != r.headers.end() && it->second.rfind("/login", 0) == 0;
    }
    return false;
  }

  static std::string* dir_;
  static std::map<std::string, std::string>* tokens_;
  static Daemon* daemon_;
};

std::string* HostileRoutes::dir_ = nullptr;
std::map<std::string, std::string>* HostileRoutes::tokens_ = nullptr;
Daemon* HostileRoutes::daemon_ = nullptr;

TEST_F(HostileRoutes, TheRouteTableIsTheDaemonsAndCoversTheTokenRoutes) {
  const auto& routes = route_table();
  EXPECT_GE(routes.size(), 60u);
  int token_routes = 0;
  for (const auto& r : routes) token_routes += r.pattern.rfind("/api/v1/tokens", 0) == 0;
  EXPECT_EQ(token_routes, 3);  // GET and POST /api/v1/tokens, DELETE /api/v1/tokens/{key_id}
}

TEST_F(HostileRoutes, EveryRouteCredentialAndSpellingGetsTheRoleItNeedsOrA400) {
  const std::vector<std::string> credentials = {"none", "read", "write", "admin", "revoked admin", "bogus"};
  const int role_of[] = {-1, 0, 1, 2, -1, -1};
  int tried = 0, refused_400 = 0, refused_guard = 0, admitted = 0;
  for (const RouteKey& route : route_table()) {
    const std::string path = instantiate(route.pattern);
    for (const Spelling& spelling : spellings(path)) {
      for (std::size_t c = 0; c < credentials.size(); ++c) {
        const RawResponse r = send(route.method, spelling.path, credentials[c]);
        ++tried;
        const std::string what = route.method + " " + spelling.path + " (" + spelling.name + ", " + credentials[c] + ") → " +
                                 std::to_string(r.status) + " " + r.body.substr(0, 200);
        ASSERT_NE(r.status, 0) << what << ": no answer";
        ASSERT_LT(r.status, 500) << what;
        if (!spelling.canonical) {
          EXPECT_EQ(r.status, 400) << what;
          EXPECT_NE(r.body.find("not canonical"), std::string::npos) << what;
          ++refused_400;
          continue;
        }
        const bool may = public_route(route) || (role_of[c] >= 0 && role_of[c] >= needed_role(route));
        if (may) {
          EXPECT_FALSE(refused_by_guard(route.method, r)) << what;
          ++admitted;
        } else {
          EXPECT_TRUE(refused_by_guard(route.method, r)) << what;
          if (role_of[c] >= 0) {
            EXPECT_EQ(r.status, 403) << what;
          }
          ++refused_guard;
        }
      }
    }
  }
  for (const char* spelt : {"/api/v1%2ftokens", "/api/v1%2Ftokens", "/api%2Fv1/tokens", "/api/v1/tokens%2F", "/api/v1/%74okens/.."}) {
    for (std::size_t c = 0; c < credentials.size(); ++c) {
      const RawResponse r = send("GET", spelt, credentials[c]);
      ++tried;
      ++refused_400;
      EXPECT_EQ(r.status, 400) << spelt << " " << credentials[c] << " → " << r.raw.substr(0, 300);
    }
  }
  std::printf("[ routes ] %zu routes, %d requests: %d non-canonical (400), %d refused by the guard, %d admitted\n", route_table().size(), tried,
              refused_400, refused_guard, admitted);
  EXPECT_TRUE(daemon_->running());
  // The one the issue found, spelt out: no token was minted by any of the requests above.
  const auto tokens = raw_exchange(daemon_->port(), "GET /api/v1/tokens HTTP/1.1\r\nHost: x\r\nConnection: close\r\nAuthorization: Bearer " +
                                                        tokens_->at("admin") + "\r\n\r\n");
  ASSERT_EQ(tokens.status, 200) << tokens.raw;
  EXPECT_EQ(Json::parse(tokens.body)["items"].size(), 4u) << tokens.body;
}

// Whatever a read token GETs, nothing stored changes (issue 19: GET …/tuning-sessions/{id}/
// feedforward above u_limit marked another user's session diverged). Every GET route of the
// table, filled with the ids of real records of each kind, with and without a reference_id,
// against an SQLite snapshot taken before and after.
TEST_F(HostileRoutes, NoGetAReadTokenCanMakeChangesAnythingStored) {
  const std::string admin = "Authorization: Bearer " + tokens_->at("admin") + "\r\n";
  const auto post = [&](const std::string& path, const Json& body) {
    const std::string text = body.dump();
    const RawResponse r = raw_exchange(daemon_->port(), "POST " + path + " HTTP/1.1\r\nHost: x\r\nConnection: close\r\n" + admin +
                                                            "Content-Type: application/json\r\nContent-Length: " + std::to_string(text.size()) +
                                                            "\r\n\r\n" + text, 120.0);
    EXPECT_LT(r.status, 300) << path << ": " << r.body.substr(0, 300);
    return r.status < 300 ? Json::parse(r.body) : Json::object();
  };
  const auto get = [&](const std::string& path, const std::string& credential) {
    return send("GET", path, credential);
  };
  const int axis = post("/api/v1/axes", {{"name", "dai"}, {"preset", "dai-double-mass"}})["id"];
  const int ref = post("/api/v1/references", {{"name", "move"}, {"sample_time", 2e-4}, {"kind", "fourth_order"}, {"distance", 0.01},
                                               {"velocity", 0.2}, {"acceleration", 10}, {"jerk", 1000}, {"snap", 1e6}, {"dwell", 0.02}})["id"];
  const Json trial = post("/api/v1/axes/" + std::to_string(axis) + "/simulate", {{"reference_id", ref}});
  const int ilc = post("/api/v1/axes/" + std::to_string(axis) + "/ilc-sessions", {{"reference_id", ref}, {"stage", "sim"}})["id"];
  const int run = post("/api/v1/ilc-sessions/" + std::to_string(ilc) + "/run", {{"iterations", 2}})["job_id"];
  EXPECT_EQ(Json::parse(get("/api/v1/jobs/" + std::to_string(run) + "?wait=60", "admin").body)["status"], "succeeded");
  const int fit = post("/api/v1/jobs", {{"kind", "ff_fit"}, {"params", {{"ilc_session_id", ilc}}}})["id"];
  const Json fitted = Json::parse(get("/api/v1/jobs/" + std::to_string(fit) + "?wait=60", "admin").body);
  const int controller = fitted["result"]["controller_id"];
  // A lab tuning session one task in, whose next feedforward is above its u_limit.
  const int tuning = post("/api/v1/axes/" + std::to_string(axis) + "/tuning-sessions",
                          {{"method", "basis"}, {"stage", "lab"}, {"estimator", "least_squares"}, {"u_limit", 1e-9}})["id"];
  const Json signals = Json::parse(get("/api/v1/trials/" + std::to_string(trial["id"].get<int>()) + "/signals", "admin").body);
  const std::string issued = "tuning-" + std::to_string(tuning) + "-0-" + std::to_string(ref);
  post("/api/v1/tuning-sessions/" + std::to_string(tuning) + "/trials",
       {{"reference_id", ref}, {"signals", {{"e", signals["e"]}, {"y", signals["y"]}}}, {"feedforward_id", issued}});
  EXPECT_EQ(get("/api/v1/tuning-sessions/" + std::to_string(tuning) + "/feedforward?reference_id=" + std::to_string(ref), "read").status, 409);

  const std::map<std::string, int> ids = {{"axes", axis},   {"references", ref}, {"trials", trial["id"]}, {"ilc-sessions", ilc},
                                          {"jobs", fit},    {"controllers", controller}, {"tuning-sessions", tuning}};
  const std::string before = sqlite_contents(*dir_ + "/fftune.db");
  int requests = 0;
  for (const RouteKey& route : route_table()) {
    if (route.method != "GET") continue;
    std::string path;
    std::string kind;
    for (const std::string& seg : server::split_path(route.pattern)) {
      path += "/";
      if (seg == "{id}") {
        const auto it = ids.find(kind);
        path += it != ids.end() ? std::to_string(it->second) : "1";
      } else if (seg == "{name}") {
        path += "error.png";
      } else if (seg.front() == '{') {
        path += "axes";
      } else {
        path += seg;
        kind = seg;
      }
    }
    if (path.empty()) path = "/";
    for (const std::string& query : std::vector<std::string>{"", "?reference_id=" + std::to_string(ref), "?reference_id=" + std::to_string(ref) + "&format=csv"}) {
      const RawResponse r = get(path + query, "read");
      ++requests;
      EXPECT_NE(r.status, 0) << path + query;
      EXPECT_LT(r.status, 500) << path + query << ": " << r.body.substr(0, 300);
    }
  }
  EXPECT_GT(requests, 100);
  EXPECT_EQ(sqlite_contents(*dir_ + "/fftune.db"), before) << "a GET changed what is stored";
  EXPECT_EQ(Json::parse(get("/api/v1/tuning-sessions/" + std::to_string(tuning), "read").body)["status"], "waiting_for_trial");
}

}  // namespace
}  // namespace fftune::testing
