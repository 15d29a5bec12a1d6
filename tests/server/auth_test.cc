// Users, tokens and roles against a real fftuned: tokens from `fftuned token create`, the roles'
// limits, created_by, refused tokens (malformed, unknown, wrong secret, revoked, expired, in the
// query string), the login cookie of the report pages, the admin token API, proxy mode, and the
// refusal to serve a non-loopback address without authentication.
#include <sqlite3.h>
#include <unistd.h>

#include <cstdio>
#include <set>

#include "tests/server/daemon_fixture.h"

namespace fftune::testing {
namespace {

/// One statement on the daemon's SQLite file, outside fftuned (the test's own view of what is stored).
std::vector<std::vector<std::string>> query(const std::string& db_path, const std::string& sql) {
  sqlite3* db = nullptr;
  std::vector<std::vector<std::string>> rows;
  if (sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr) != SQLITE_OK) {
    ADD_FAILURE() << "cannot open " << db_path;
    return rows;
  }
  sqlite3_busy_timeout(db, 5000);
  sqlite3_stmt* stmt = nullptr;
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt, nullptr) != SQLITE_OK) {
    ADD_FAILURE() << sqlite3_errmsg(db) << " in " << sql;
  } else {
    while (sqlite3_step(stmt) == SQLITE_ROW) {
      std::vector<std::string> row;
      for (int i = 0; i < sqlite3_column_count(stmt); ++i) {
        const unsigned char* text = sqlite3_column_text(stmt, i);
        row.emplace_back(text ? reinterpret_cast<const char*>(text) : "");
      }
      rows.push_back(std::move(row));
    }
  }
  sqlite3_finalize(stmt);
  sqlite3_close(db);
  return rows;
}

httplib::Headers bearer(const std::string& token) { return {{"Authorization", "Bearer " + token}}; }

const Json kAxis = {{"name", "x"}, {"preset", "dai-double-mass"}};

class AuthTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/fftune-auth-XXXXXX";
    dir_ = mkdtemp(tmpl);
    storage_ = "sqlite:" + dir_ + "/fftune.db";
    reader_ = create_token("bob", "read");
    writer_ = create_token("alice", "write");
    admin_ = create_token("root", "admin");
  }
  void TearDown() override {
    daemon_.reset();
    std::system(("rm -rf '" + dir_ + "'").c_str());
  }

  std::string create_token(const std::string& user, const std::string& role) { return fftune::testing::create_token(storage_, user, role); }
  void start(const std::string& args = "--auth on") { daemon_ = std::make_unique<Daemon>(args, dir_); }

  httplib::Client client() const {
    httplib::Client c("127.0.0.1", daemon_->port());
    c.set_read_timeout(30, 0);
    return c;
  }
  httplib::Result post_axis(const httplib::Headers& headers) { return client().Post("/api/v1/axes", headers, kAxis.dump(), "application/json"); }
  std::int64_t count(const std::string& table) { return std::stoll(query(dir_ + "/fftune.db", "SELECT count(*) FROM " + table)[0][0]); }

  std::string dir_, storage_, reader_, writer_, admin_;
  std::unique_ptr<Daemon> daemon_;
};

// `fftuned token` without --storage wrote another database than the daemon's when run from
// another directory: FFTUNE_STORAGE is the default of every command, and the token's output
// names the database it went to.
TEST_F(AuthTest, TokenCreateFindsTheDatabaseOfFftuneStorageAndNamesIt) {
  const std::string db = dir_ + "/by-env.db";
  const auto [status, out] = run_command("cd / && FFTUNE_STORAGE='sqlite:" + db + "' " + std::string(FFTUNED_BINARY) + " token create --user env --role read");
  ASSERT_EQ(status, 0) << out;
  EXPECT_NE(out.find("stored in sqlite:" + db), std::string::npos) << out;
  EXPECT_EQ(query(db, "SELECT user_name FROM tokens")[0][0], "env");
  const auto [pg_status, pg_out] = run_command("FFTUNE_STORAGE='postgresql://u:secret@127.0.0.1:1/none' " + std::string(FFTUNED_BINARY) + " token list");
  EXPECT_NE(pg_status, 0);
  EXPECT_EQ(pg_out.find("secret"), std::string::npos) << pg_out;
}

TEST_F(AuthTest, TokenCreatePrintsATokenOfTheDocumentedForm) {
  for (const std::string& t : {reader_, writer_, admin_}) {
    ASSERT_EQ(t.size(), 7u + 12u + 1u + 64u) << t;
    EXPECT_EQ(t.substr(0, 7), "fftune_");
    EXPECT_EQ(t[19], '_');
    EXPECT_EQ(t.find_first_not_of("0123456789abcdef", 20), std::string::npos) << t;
  }
  EXPECT_NE(reader_, writer_);
}

TEST_F(AuthTest, TheDatabaseKeepsOnlyASaltedSha256OfTheSecret) {
  const auto rows = query(dir_ + "/fftune.db", "SELECT key_id, user_name, role, salt_hex, hash_hex FROM tokens ORDER BY id");
  ASSERT_EQ(rows.size(), 3u);
  const std::string secret = writer_.substr(20);
  EXPECT_EQ(rows[1][0], writer_.substr(7, 12));
  EXPECT_EQ(rows[1][1], "alice");
  EXPECT_EQ(rows[1][2], "write");
  // No column holds the secret.
  for (const auto& row : query(dir_ + "/fftune.db", "SELECT * FROM tokens")) {
    for (const std::string& cell : row) EXPECT_EQ(cell.find(secret), std::string::npos) << cell;
  }
  // The hash is SHA-256(salt bytes ‖ secret text) — checked with coreutils' sha256sum, not our code.
  const std::string& salt = rows[1][3];
  ASSERT_EQ(salt.size(), 32u);
  std::string escaped;
  for (std::size_t i = 0; i < salt.size(); i += 2) {
    char octal[8];
    std::snprintf(octal, sizeof octal, "\\%03o", static_cast<unsigned>(std::stoul(salt.substr(i, 2), nullptr, 16)));
    escaped += octal;  // POSIX printf knows octal escapes (dash's has no \x)
  }
  const auto [status, out] = run_command("printf '" + escaped + secret + "' | sha256sum");
  ASSERT_EQ(status, 0);
  EXPECT_EQ(out.substr(0, 64), rows[1][4]);
  EXPECT_NE(rows[0][3], rows[1][3]) << "every token has its own salt";
}

TEST_F(AuthTest, WithoutATokenTheApiIs401AndHealthStaysPublic) {
  start();
  auto r = client().Get("/api/v1/axes");
  ASSERT_TRUE(r);
  EXPECT_TRUE(is_problem(r, 401));
  EXPECT_EQ(r->get_header_value("WWW-Authenticate"), "Bearer realm=\"fftune\"");
  EXPECT_NE(body_json(r)["detail"].get<std::string>().find("Authorization: Bearer"), std::string::npos);
  r = client().Get("/api/v1/health");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  r = post_axis({});
  EXPECT_TRUE(is_problem(r, 401));
  EXPECT_EQ(count("axes"), 0);
}

TEST_F(AuthTest, ReadMayGetButNotCreateWriteMayCreateButNotDeleteAdminMayDelete) {
  start();
  auto r = client().Get("/api/v1/axes", bearer(reader_));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  r = post_axis(bearer(reader_));
  EXPECT_TRUE(is_problem(r, 403));
  EXPECT_NE(body_json(r)["detail"].get<std::string>().find("user bob has the read role; creating and running needs write"), std::string::npos)
      << r->body;
  EXPECT_EQ(count("axes"), 0);

  r = post_axis(bearer(writer_));
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 201) << r->body;
  const std::int64_t id = body_json(r)["id"];
  const std::string path = "/api/v1/axes/" + std::to_string(id);
  r = client().Delete(path, bearer(writer_));
  EXPECT_TRUE(is_problem(r, 403));
  EXPECT_EQ(count("axes"), 1);
  r = client().Delete(path, bearer(admin_));
  ASSERT_TRUE(r);
  EXPECT_LT(r->status, 300) << r->body;
  EXPECT_EQ(count("axes"), 0);
}

TEST_F(AuthTest, EveryCreatedRecordIsStampedWithTheTokensUser) {
  start();
  auto r = post_axis(bearer(writer_));
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 201) << r->body;
  const std::int64_t axis = body_json(r)["id"];
  EXPECT_EQ(body_json(r)["created_by"], "alice");
  r = client().Post("/api/v1/references", bearer(writer_),
                    Json{{"name", "t1"}, {"sample_time", 2e-4}, {"kind", "fourth_order"}, {"distance", 0.01}, {"velocity", 0.2}, {"acceleration", 10},
                         {"jerk", 1000}, {"snap", 1e6}, {"dwell", 0.01}}.dump(),
                    "application/json");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 201) << r->body;
  const std::int64_t ref = body_json(r)["id"];
  const std::string axis_path = "/api/v1/axes/" + std::to_string(axis);
  r = client().Post(axis_path + "/simulate", bearer(writer_), Json{{"reference_id", ref}}.dump(), "application/json");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 201) << r->body;
  r = client().Post(axis_path + "/ilc-sessions", bearer(writer_), Json{{"reference_id", ref}}.dump(), "application/json");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 201) << r->body;
  const std::string session = "/api/v1/ilc-sessions/" + std::to_string(body_json(r)["id"].get<int>());
  r = client().Post(session + "/run", bearer(writer_), Json{{"iterations", 2}}.dump(), "application/json");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 202) << r->body;
  const Json job = body_json(client().Get("/api/v1/jobs/" + std::to_string(body_json(r)["job_id"].get<int>()) + "?wait=60", bearer(reader_)));
  EXPECT_EQ(job["status"], "succeeded") << job.dump();
  // Every record — including the trials the job stored for the session — carries alice.
  for (const std::string table : {"axes", "references_", "trials", "jobs", "ilc_sessions"}) {
    const auto rows = query(dir_ + "/fftune.db", "SELECT created_by FROM " + table);
    EXPECT_FALSE(rows.empty()) << table;
    for (const auto& row : rows) EXPECT_EQ(row[0], "alice") << table;
  }
  EXPECT_EQ(count("trials"), 3);  // the simulated one and two iterations
  r = client().Get("/api/v1/me", bearer(reader_));
  ASSERT_TRUE(r);
  EXPECT_EQ(body_json(r), (Json{{"user", "bob"}, {"role", "read"}, {"auth", "tokens"}}));
}

TEST_F(AuthTest, RefusedTokensAllGetOneAnswerAndTheReasonGoesToTheLog) {
  start();
  std::string wrong_secret = writer_;
  wrong_secret.back() = wrong_secret.back() == '0' ? '1' : '0';
  const std::string unknown = "fftune_000000000000_" + writer_.substr(20);
  const auto [status, out] = run_command(std::string(FFTUNED_BINARY) + " token revoke " + reader_.substr(7, 12) + " --storage " + storage_);
  ASSERT_EQ(status, 0) << out;
  const std::string expired = create_token("carol", "write");
  query(dir_ + "/fftune.db", "UPDATE tokens SET expires_at = '2020-01-01T00:00:00.000Z' WHERE user_name = 'carol'");

  std::set<std::string> details;
  for (const std::string& token : {std::string("nonsense"), unknown, wrong_secret, reader_, expired}) {
    const auto r = client().Get("/api/v1/axes", bearer(token));
    ASSERT_TRUE(r);
    EXPECT_TRUE(is_problem(r, 401)) << token;
    details.insert(body_json(r)["detail"].get<std::string>());
  }
  EXPECT_EQ(details, (std::set<std::string>{"the token is not valid (unknown, revoked or expired)"}));
  const auto basic = client().Get("/api/v1/axes", {{"Authorization", "Basic YWxpY2U6eA=="}});
  EXPECT_TRUE(is_problem(basic, 401));
  const std::string log = daemon_->log();
  for (const char* reason : {"not of the form", "no such key id", "wrong secret", "revoked", "expired"}) {
    EXPECT_NE(log.find(reason), std::string::npos) << reason;
  }
  EXPECT_EQ(log.find(writer_.substr(20)), std::string::npos) << "a secret must never reach the log";
}

TEST_F(AuthTest, ATokenInTheQueryStringIsRefusedEvenAValidOne) {
  start();
  for (const char* name : {"access_token", "token"}) {
    const auto r = client().Get("/api/v1/axes?" + std::string(name) + "=" + writer_, bearer(writer_));
    ASSERT_TRUE(r);
    EXPECT_TRUE(is_problem(r, 400, name)) << r->body;
  }
}

TEST_F(AuthTest, TheLoginCookieReadsReportsButCannotWrite) {
  start();
  auto r = client().Get("/reports/axes/1?window=5");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 303);
  // cpp-httplib's client percent-decodes Location; curl shows the header as sent.
  const auto [curl_status, head] = run_command("curl -sI 'http://127.0.0.1:" + std::to_string(daemon_->port()) + "/reports/axes/1?window=5'");
  ASSERT_EQ(curl_status, 0) << head;
  EXPECT_NE(head.find("Location: /login?next=/reports/axes/1%3Fwindow%3D5"), std::string::npos) << head;
  r = client().Get("/login?next=/reports");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_NE(r->body.find("type=\"password\""), std::string::npos);

  r = client().Post("/login", "token=" + reader_ + "&next=%2Freports%3Fsection%3Daxes", "application/x-www-form-urlencoded");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 303);
  EXPECT_EQ(r->get_header_value("Location"), "/reports?section=axes");
  const std::string cookie = r->get_header_value("Set-Cookie");
  EXPECT_NE(cookie.find("HttpOnly"), std::string::npos);
  EXPECT_NE(cookie.find("SameSite=Strict"), std::string::npos);
  const std::string pair = cookie.substr(0, cookie.find(';'));
  EXPECT_EQ(pair, "fftune_token=" + reader_);

  r = client().Get("/reports", {{"Cookie", "theme=dark; " + pair}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  // A cookie is never enough to change anything, whatever the token's role.
  r = client().Post("/login", "token=" + admin_, "application/x-www-form-urlencoded");
  const std::string admin_pair = r->get_header_value("Set-Cookie").substr(0, r->get_header_value("Set-Cookie").find(';'));
  r = client().Post("/api/v1/axes", {{"Cookie", admin_pair}}, kAxis.dump(), "application/json");
  EXPECT_TRUE(is_problem(r, 401));
  r = client().Delete("/api/v1/axes/1", {{"Cookie", admin_pair}});
  EXPECT_TRUE(is_problem(r, 401));
  EXPECT_EQ(count("axes"), 0);

  // A bad token gets the form again; a next= off this server is not followed.
  r = client().Post("/login", "token=fftune_nope&next=%2Freports", "application/x-www-form-urlencoded");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 401);
  EXPECT_NE(r->body.find("not valid"), std::string::npos);
  for (const char* next : {"%2F%2Fevil.example", "https%3A%2F%2Fevil.example", "%2F%5Cevil.example"}) {
    r = client().Post("/login", "token=" + reader_ + "&next=" + next, "application/x-www-form-urlencoded");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->get_header_value("Location"), "/reports") << next;
  }
  r = client().Post("/logout", "", "application/x-www-form-urlencoded");
  ASSERT_TRUE(r);
  EXPECT_NE(r->get_header_value("Set-Cookie").find("Max-Age=0"), std::string::npos);
}

TEST_F(AuthTest, AnAdminManagesTokensOverTheApiAndARevokedTokenStopsAtOnce) {
  start();
  auto r = client().Post("/api/v1/tokens", bearer(admin_), Json{{"user", "dave"}, {"role", "write"}, {"valid_days", 30}}.dump(), "application/json");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 201) << r->body;
  const Json issued = body_json(r);
  const std::string dave = issued["token"];
  EXPECT_EQ(issued["user"], "dave");
  EXPECT_EQ(issued["status"], "active");
  EXPECT_TRUE(issued["expires_at"].is_string());
  EXPECT_EQ(post_axis(bearer(dave))->status, 201);

  r = client().Get("/api/v1/tokens", bearer(admin_));
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200);
  const Json list = body_json(r);
  EXPECT_EQ(list["total"], 4);
  for (const Json& t : list["items"]) {
    EXPECT_FALSE(t.contains("hash_hex") || t.contains("salt_hex") || t.contains("token")) << t.dump();
  }
  EXPECT_EQ(r->body.find(dave.substr(20)), std::string::npos);

  EXPECT_TRUE(is_problem(client().Get("/api/v1/tokens", bearer(writer_)), 403));
  EXPECT_TRUE(is_problem(client().Post("/api/v1/tokens", bearer(writer_), Json{{"user", "eve"}, {"role", "admin"}}.dump(), "application/json"), 403));
  EXPECT_TRUE(is_problem(client().Post("/api/v1/tokens", bearer(admin_), Json{{"user", "eve"}, {"role", "root"}}.dump(), "application/json"), 400, "role"));
  EXPECT_TRUE(is_problem(client().Post("/api/v1/tokens", bearer(admin_), Json{{"user", "e ve"}, {"role", "read"}}.dump(), "application/json"), 400, "user"));
  EXPECT_EQ(count("tokens"), 4);

  r = client().Delete("/api/v1/tokens/" + dave.substr(7, 12), bearer(admin_));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(body_json(r)["status"], "revoked");
  EXPECT_TRUE(is_problem(post_axis(bearer(dave)), 401));
  EXPECT_TRUE(is_problem(client().Delete("/api/v1/tokens/ffffffffffff", bearer(admin_)), 404));
}

TEST_F(AuthTest, ProxyModeTrustsTheNamedHeaderWithItsRole) {
  start("--auth proxy --proxy-user-header X-Remote-User --proxy-role write");
  EXPECT_TRUE(is_problem(post_axis({}), 401));
  EXPECT_TRUE(is_problem(post_axis({{"X-Remote-User", "carol; DROP TABLE axes"}}), 401));
  auto r = post_axis({{"X-Remote-User", "carol"}});
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 201) << r->body;
  EXPECT_EQ(body_json(r)["created_by"], "carol");
  EXPECT_TRUE(is_problem(client().Delete("/api/v1/axes/1", {{"X-Remote-User", "carol"}}), 403));
  // Tokens mean nothing here: the proxy is the authority.
  EXPECT_TRUE(is_problem(post_axis(bearer(admin_)), 401));
}

TEST_F(AuthTest, ServeRefusesANonLoopbackAddressWithoutAuthentication) {
  const std::string base = std::string(FFTUNED_BINARY) + " serve --port 0 --storage " + storage_;
  auto [status, out] = run_command(base + " --listen 0.0.0.0 --auth off");
  EXPECT_EQ(status, 2);
  EXPECT_NE(out.find("refusing to listen on 0.0.0.0 without authentication"), std::string::npos) << out;
  std::tie(status, out) = run_command(base + " --listen 0.0.0.0 --auth proxy");
  EXPECT_EQ(status, 2);
  EXPECT_NE(out.find("--proxy-user-header"), std::string::npos) << out;
  std::tie(status, out) = run_command(base + " --auth sometimes");
  EXPECT_EQ(status, 2);
  EXPECT_NE(out.find("expected on, off or proxy"), std::string::npos) << out;
}

TEST_F(AuthTest, TokenCliListsAndRevokes) {
  auto [status, out] = run_command(std::string(FFTUNED_BINARY) + " token list --storage " + storage_);
  ASSERT_EQ(status, 0) << out;
  EXPECT_NE(out.find(writer_.substr(7, 12)), std::string::npos);
  EXPECT_NE(out.find("alice"), std::string::npos);
  EXPECT_EQ(out.find(writer_.substr(20)), std::string::npos) << "list never shows a secret";
  std::tie(status, out) = run_command(std::string(FFTUNED_BINARY) + " token revoke 123456abcdef --storage " + storage_);
  EXPECT_EQ(status, 1);
  EXPECT_NE(out.find("no token with key id 123456abcdef"), std::string::npos) << out;
  std::tie(status, out) = run_command(std::string(FFTUNED_BINARY) + " token create --user 'a b' --role read --storage " + storage_);
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("user"), std::string::npos) << out;
  std::tie(status, out) = run_command(std::string(FFTUNED_BINARY) + " token create --user x --role god --storage " + storage_);
  EXPECT_EQ(status, 2);
  EXPECT_EQ(count("tokens"), 3);
}

}  // namespace
}  // namespace fftune::testing
