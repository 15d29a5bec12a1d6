#include "tests/server/daemon_fixture.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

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
  const std::string command = std::string(FFTUNED_BINARY) + " serve --port 0 --storage sqlite:" + db_path_ + " --port-file " +
                              port_file + " " + extra_args;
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
  return client(port_).Get(path.c_str(), headers);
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
