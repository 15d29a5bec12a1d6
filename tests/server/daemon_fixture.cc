#include "tests/server/daemon_fixture.h"

#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cctype>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include "server/api/api.h"
#include "server/jobs/ff_jobs.h"
#include "server/jobs/ilc_jobs.h"
#include "storage/repository.h"
#include "tests/server/json_schema_check.h"

namespace fftune::testing {

Daemon::Daemon(const std::string& extra_args, const std::string& database_dir) {
  if (database_dir.empty()) {
    char tmpl[] = "/tmp/fftune-api-XXXXXX";
    dir_ = mkdtemp(tmpl);
  } else {
    dir_ = database_dir;
    own_dir_ = false;
  }
  db_path_ = dir_ + "/fftune.db";
  log_path_ = dir_ + "/fftuned.log";
  const std::string port_file = dir_ + "/port";
  std::remove(port_file.c_str());
  // extra_args may name another storage (a PostgreSQL URL); the SQLite file here is the default.
  const std::string storage = extra_args.find("--storage") == std::string::npos ? " --storage sqlite:" + db_path_ : "";
  const std::string command = std::string(FFTUNED_BINARY) + " serve --port 0" + storage + " --port-file " + port_file + " " + extra_args;
  pid_ = fork();
  if (pid_ == 0) {
    const int fd = ::open(log_path_.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    execl("/bin/sh", "sh", "-c", ("exec " + command).c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  for (int i = 0; i < 200; ++i) {
    std::ifstream in(port_file);
    if (in >> port_) break;
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
  }
  if (port_ <= 0) ADD_FAILURE() << "fftuned did not start: " << log();
}

Daemon::~Daemon() {
  stop();
  if (own_dir_) std::system(("rm -rf '" + dir_ + "'").c_str());
}

int Daemon::stop() {
  if (pid_ <= 0) return -1;
  check_stored_jobs();
  kill(pid_, SIGTERM);
  int status = 0;
  waitpid(pid_, &status, 0);
  pid_ = -1;
  return status;
}

void Daemon::kill_hard() {
  if (pid_ <= 0) return;
  kill(pid_, SIGKILL);
  int status = 0;
  waitpid(pid_, &status, 0);
  pid_ = -1;
}

std::string Daemon::log() const {
  std::ifstream in(log_path_);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

namespace {
httplib::Client client(int port) {
  httplib::Client c("127.0.0.1", port);
  c.set_read_timeout(60, 0);
  return c;
}
}  // namespace

httplib::Result Daemon::get(const std::string& path, const httplib::Headers& headers) const {
  httplib::Result r = client(port_).Get(path.c_str(), headers);
  static const std::regex job_path("^/api/v1/jobs/[0-9]+(\\?.*)?$");
  if (r && r->status == 200 && std::regex_match(path, job_path)) {
    try {
      check_job(Json::parse(r->body), headers);
    } catch (const Json::exception& e) {
      ADD_FAILURE() << "GET " << path << " answered no job: " << e.what();
    }
  }
  return r;
}

void with_registrations(const std::function<void(const server::JobRunner&, const server::Router&)>& read) {
  static int calls = 0;
  const std::string dir =
      std::filesystem::temp_directory_path() / ("fftune-registrations-" + std::to_string(getpid()) + "-" + std::to_string(++calls));
  std::filesystem::create_directories(dir);
  {
    std::unique_ptr<storage::Repository> repo = storage::open_repository("sqlite:" + dir + "/registrations.db");
    server::App app{*repo, server::InputLimits{}, "test", {}};
    server::JobRunner jobs(*repo, 1, "registrations-test");
    server::register_ilc_jobs(jobs, app);
    server::register_ff_jobs(jobs, app);
    app.jobs = &jobs;
    server::Router router;
    server::register_all(router, app);
    read(jobs, router);
  }
  std::filesystem::remove_all(dir);
}

Json Daemon::run_job(const std::string& kind, const Json& params) const {
  const auto r = post_json("/api/v1/jobs", {{"kind", kind}, {"params", params}});
  EXPECT_TRUE(r && r->status == 202) << kind << ": " << (r ? r->body : "no response");
  if (!r || r->status != 202) return Json::object();
  const auto done = get("/api/v1/jobs/" + std::to_string(body_json(r)["id"].get<std::int64_t>()) + "?wait=60");
  EXPECT_TRUE(done && done->status == 200) << kind << ": " << (done ? done->body : "no response");
  return done ? body_json(done) : Json::object();
}

Json Daemon::succeeded_job(const std::string& kind, const Json& params) const {
  const Json j = run_job(kind, params);
  EXPECT_EQ(j.value("status", ""), "succeeded") << j.dump().substr(0, 2000);
  return j;
}

void Daemon::check_job(const Json& job, const httplib::Headers& headers) const {
  if (!job.is_object() || !job.contains("id") || job.value("status", "") != "succeeded") return;
  const std::int64_t id = job["id"].get<std::int64_t>();
  const std::string kind = job.value("kind", "");
  Json schemas;
  {
    std::lock_guard lock(checks_mutex_);
    if (kinds_.is_null()) {
      httplib::Client c("127.0.0.1", port_);
      c.set_read_timeout(10, 0);
      const auto r = c.Get("/api/v1/jobs/kinds", headers);
      if (!r || r->status != 200) return;  // e.g. a test without a token on an --auth on daemon
      kinds_ = Json::object();
      const Json listed = Json::parse(r->body);
      for (const auto& k : listed.at("items")) kinds_[k.at("kind").get<std::string>()] = k;
    }
    if (!kinds_.contains(kind)) {
      ADD_FAILURE() << "job " << id << " has kind '" << kind << "', which GET /api/v1/jobs/kinds does not list";
      return;
    }
    schemas = kinds_[kind];
  }
  const SchemaCheck check(schemas.at("result_schema"));
  std::vector<std::string> problems = check.check(job.value("result", Json()), schemas["result_schema"], "result");
  // The params as stored (normalized: defaults filled in, fields the daemon sets) are described
  // by the kind's params_schema too, which is closed: nothing is stored that it does not name.
  if (job.contains("params")) {
    for (auto& p : SchemaCheck(schemas.at("params_schema")).check(job["params"], schemas["params_schema"], "params")) problems.push_back(std::move(p));
  }
  // Signal names (GET /api/v1/jobs/{id} lists them) against the kind's x-signals, "{…}" a wildcard.
  for (const auto& name : job.value("signals", Json::array())) {
    bool known = false;
    for (const auto& s : schemas["result_schema"].value("x-signals", Json::array())) {
      std::string re;
      const std::string pattern = s.at("name");
      for (std::size_t i = 0; i < pattern.size(); ++i) {
        if (pattern[i] == '{') {
          i = pattern.find('}', i);
          re += ".+";
        } else {
          re += std::isalnum(static_cast<unsigned char>(pattern[i])) || pattern[i] == '_' ? std::string(1, pattern[i]) : std::string("\\") + pattern[i];
        }
      }
      known = known || std::regex_match(name.get<std::string>(), std::regex(re));
    }
    if (!known) problems.push_back("signals: '" + name.get<std::string>() + "' is not among the kind's x-signals");
  }
  {
    std::lock_guard lock(checks_mutex_);
    if (!checked_.insert(id).second) return;  // reported once
  }
  for (const auto& p : problems) ADD_FAILURE() << "job " << id << " (" << kind << ") against its kind's schemas: " << p;
}

void Daemon::check_stored_jobs() const {
  httplib::Client c("127.0.0.1", port_);
  c.set_read_timeout(10, 0);
  for (int offset = 0; offset < 5000; offset += 200) {
    const auto r = c.Get(("/api/v1/jobs?status=succeeded&limit=200&offset=" + std::to_string(offset)).c_str());
    if (!r || r->status != 200) return;  // not answering, or asking for a token: nothing to check
    Json page;
    try {
      page = Json::parse(r->body);
    } catch (const Json::exception&) {
      return;
    }
    for (const auto& job : page.value("items", Json::array())) {
      bool done = false;
      {
        std::lock_guard lock(checks_mutex_);
        done = checked_.count(job.value("id", std::int64_t{0})) > 0;
      }
      if (!done) check_job(job);
    }
    if (offset + 200 >= page.value("total", 0)) return;
  }
}
httplib::Result Daemon::post_json(const std::string& path, const Json& body) const {
  return client(port_).Post(path.c_str(), body.dump(), "application/json");
}
httplib::Result Daemon::post(const std::string& path, const std::string& body, const std::string& content_type) const {
  return client(port_).Post(path.c_str(), body, content_type.c_str());
}
httplib::Result Daemon::patch_json(const std::string& path, const Json& body) const {
  return client(port_).Patch(path.c_str(), body.dump(), "application/json");
}
httplib::Result Daemon::del(const std::string& path) const { return client(port_).Delete(path.c_str()); }

std::string sqlite_integrity_check(const std::string& db_path) {
  sqlite3* h = nullptr;
  if (sqlite3_open_v2(db_path.c_str(), &h, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    sqlite3_close(h);
    return "cannot open " + db_path;
  }
  std::string result;
  sqlite3_exec(
      h, "PRAGMA integrity_check",
      [](void* out, int, char** v, char**) {
        *static_cast<std::string*>(out) += v[0] ? v[0] : "";
        return 0;
      },
      &result, nullptr);
  sqlite3_close(h);
  return result;
}

std::string sqlite_contents(const std::string& db_path) {
  sqlite3* h = nullptr;
  if (sqlite3_open_v2(db_path.c_str(), &h, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    sqlite3_close(h);
    return "cannot open " + db_path;
  }
  sqlite3_busy_timeout(h, 5000);
  const auto rows = [h](const std::string& sql) {
    std::string out;
    sqlite3_stmt* stmt = nullptr;
    if (sqlite3_prepare_v2(h, sql.c_str(), -1, &stmt, nullptr) != SQLITE_OK) return std::string("cannot read: ") + sql;
    while (sqlite3_step(stmt) == SQLITE_ROW) {
      for (int i = 0; i < sqlite3_column_count(stmt); ++i) {
        const void* blob = sqlite3_column_blob(stmt, i);
        out.append(static_cast<const char*>(blob ? blob : ""), static_cast<std::size_t>(sqlite3_column_bytes(stmt, i)));
        out += '\x1f';
      }
      out += '\n';
    }
    sqlite3_finalize(stmt);
    return out;
  };
  std::string contents;
  std::string tables = rows("SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name");
  for (std::size_t start = 0; start < tables.size();) {
    const std::size_t end = tables.find('\n', start);
    const std::string name = tables.substr(start, tables.find('\x1f', start) - start);
    contents += "== " + name + "\n" + rows("SELECT * FROM \"" + name + "\" ORDER BY rowid");
    start = end + 1;
  }
  sqlite3_close(h);
  return contents;
}

double rss_mib(int pid, bool peak) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  const std::string key = peak ? "VmHWM:" : "VmRSS:";
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key, 0) == 0) return std::stod(line.substr(key.size())) / 1024.0;
  }
  return -1.0;
}

void reset_peak_rss(int pid) { std::ofstream("/proc/" + std::to_string(pid) + "/clear_refs") << "5"; }

Json body_json(const httplib::Result& r) {
  if (!r) {
    ADD_FAILURE() << "no response";
    return Json();
  }
  try {
    return Json::parse(r->body);
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not JSON: " << r->body.substr(0, 200);
    return Json();
  }
}

::testing::AssertionResult is_png(const httplib::Result& r) {
  if (!r) return ::testing::AssertionFailure() << "no response";
  if (r->status != 200) return ::testing::AssertionFailure() << "status " << r->status << ": " << r->body.substr(0, 300);
  if (r->get_header_value("Content-Type") != "image/png")
    return ::testing::AssertionFailure() << "content type " << r->get_header_value("Content-Type");
  if (r->body.size() < 100 || r->body.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0) return ::testing::AssertionFailure() << "no PNG signature";
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult is_problem(const httplib::Result& r, int status, const std::string& field) {
  if (!r) return ::testing::AssertionFailure() << "no response";
  if (r->status != status) return ::testing::AssertionFailure() << "status " << r->status << " != " << status << ": " << r->body;
  if (r->get_header_value("Content-Type") != "application/problem+json") {
    return ::testing::AssertionFailure() << "content type " << r->get_header_value("Content-Type");
  }
  Json j;
  try {
    j = Json::parse(r->body);
  } catch (...) {
    return ::testing::AssertionFailure() << "body is not JSON: " << r->body;
  }
  if (!j.contains("title") || !j.contains("detail") || j.value("status", 0) != status) {
    return ::testing::AssertionFailure() << "not a problem document: " << r->body;
  }
  if (!field.empty() && j.value("field", std::string()) != field) {
    return ::testing::AssertionFailure() << "field '" << j.value("field", std::string()) << "' != '" << field << "': " << r->body;
  }
  return ::testing::AssertionSuccess();
}

std::pair<int, std::string> run_command(const std::string& command) {
  std::string out;
  // In a subshell: the stderr of every part of a pipeline or list is captured, not the last's only.
  FILE* pipe = popen(("(" + command + ") 2>&1").c_str(), "r");
  if (pipe == nullptr) return {-1, ""};
  std::array<char, 4096> buffer{};
  while (std::fgets(buffer.data(), static_cast<int>(buffer.size()), pipe) != nullptr) out += buffer.data();
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

std::string create_token(const std::string& storage, const std::string& user, const std::string& role) {
  const auto [status, out] = run_command(std::string(FFTUNED_BINARY) + " token create --user " + user + " --role " + role + " --storage " + storage);
  EXPECT_EQ(status, 0) << out;
  return last_line(out);
}

std::string last_line(std::string text) {
  while (!text.empty() && text.back() == '\n') text.pop_back();
  const auto nl = text.rfind('\n');
  return nl == std::string::npos ? text : text.substr(nl + 1);
}

std::string html_unescape(std::string s) {
  const std::pair<const char*, const char*> entities[] = {{"&#x2F;", "/"}, {"&lt;", "<"}, {"&gt;", ">"}, {"&quot;", "\""},
                                                          {"&#39;", "'"}, {"&amp;", "&"}};
  for (const auto& [from, to] : entities) {
    for (std::size_t pos = 0; (pos = s.find(from, pos)) != std::string::npos; pos += std::string(to).size()) {
      s.replace(pos, std::string(from).size(), to);
    }
  }
  return s;
}

}  // namespace fftune::testing
