// fftuned export / fftuned import with the real binary: an axis's history made through the API
// (simulated and uploaded trials, an ILC session run as a job, an ff_fit controller evaluated by an
// evaluate job, a tuning session), exported from SQLite and imported into a second SQLite file and
// into PostgreSQL (when FFTUNE_TEST_POSTGRES names a server), then read back through the API of a
// daemon on the target: every answer equal, signals included (JSON numbers print the shortest text
// that reads back to the same bits, so equal text is equal bits; -0.0 and denormals are uploaded
// on purpose). Then hostile files: truncated, damaged, not an archive, a newer format version, a
// signal missing or of the wrong length, a conflicting target — each refused with a message that
// names what is wrong, exit status 1, nothing written.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>

#include "tests/server/daemon_fixture.h"
#include "tests/server/test_postgres.h"

namespace fftune::testing {
namespace {

namespace fs = std::filesystem;

struct CommandResult {
  int status = -1;     ///< exit status
  std::string output;  ///< stdout and stderr (stdout only if redirected elsewhere by the command)
};

/// Runs a shell command, capturing what it prints (run_command).
CommandResult run(const std::string& command) {
  auto [status, output] = run_command(command);
  return {status, std::move(output)};
}

std::string shell_quoted(const std::string& text) { return "'" + text + "'"; }

/// count(*) of a table in an SQLite file, outside any daemon (-1 if it cannot be read).
std::int64_t sqlite_count(const std::string& path, const std::string& table) {
  sqlite3* db = nullptr;
  std::int64_t count = -1;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
    sqlite3_stmt* statement = nullptr;
    if (sqlite3_prepare_v2(db, ("SELECT count(*) FROM " + table).c_str(), -1, &statement, nullptr) == SQLITE_OK &&
        sqlite3_step(statement) == SQLITE_ROW) {
      count = sqlite3_column_int64(statement, 0);
    }
    sqlite3_finalize(statement);
  }
  sqlite3_close(db);
  return count;
}

std::string fftuned() { return FFTUNED_BINARY; }

std::string make_temp_dir(const char* tag) {
  std::string pattern = "/tmp/fftune-" + std::string(tag) + "-XXXXXX";
  if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
  return pattern;
}

const Json kMove = {{"name", "move"},  {"sample_time", 2e-4}, {"kind", "fourth_order"}, {"distance", 0.02},
                    {"velocity", 0.3}, {"acceleration", 20.0}, {"jerk", 2000.0},      {"snap", 6e6},
                    {"lead_in", 0.005}, {"dwell", 0.02}};
const Json kShortMove = {{"name", "short move"}, {"sample_time", 2e-4}, {"kind", "fourth_order"}, {"distance", 0.01},
                         {"velocity", 0.2},      {"acceleration", 20.0}, {"jerk", 2000.0},      {"snap", 6e6},
                         {"lead_in", 0.005},     {"dwell", 0.02}};

int id_of(const httplib::Result& r) {
  const Json body = body_json(r);
  EXPECT_TRUE(body.contains("id")) << body.dump();
  return body.value("id", 0);
}

/// Waits (up to 4 × 60 s) for a job to end.
Json wait_job(const Daemon& d, int job) {
  Json j;
  for (int round = 0; round < 4; ++round) {
    j = body_json(d.get("/api/v1/jobs/" + std::to_string(job) + "?wait=60"));
    if (j.value("status", "") != "queued" && j.value("status", "") != "running") break;
  }
  EXPECT_EQ(j.value("status", ""), "succeeded") << j.dump();
  return j;
}

/// Every API answer about an axis's history: path → JSON.
std::map<std::string, Json> answers(const Daemon& d, int axis, const std::vector<int>& references) {
  std::map<std::string, Json> out;
  const auto take = [&](const std::string& path) {
    const auto r = d.get(path);
    EXPECT_TRUE(r && r->status == 200) << path << ": " << (r ? r->body : "no answer");
    out[path] = body_json(r);
    return out[path];
  };
  const std::string a = "/api/v1/axes/" + std::to_string(axis);
  take(a);
  for (const Json& t : take(a + "/trials?limit=1000")["items"]) {
    const std::string p = "/api/v1/trials/" + std::to_string(t["id"].get<int>());
    take(p);
    take(p + "/signals");
  }
  for (const Json& s : take(a + "/ilc-sessions?limit=1000")["items"]) {
    const std::string p = "/api/v1/ilc-sessions/" + std::to_string(s["id"].get<int>());
    take(p);
    take(p + "/feedforward");
  }
  for (const Json& j : take("/api/v1/jobs?limit=1000&axis_id=" + std::to_string(axis))["items"]) {
    const std::string p = "/api/v1/jobs/" + std::to_string(j["id"].get<int>());
    for (const Json& name : take(p)["signals"]) take(p + "/signals/" + name.get<std::string>());
  }
  for (const Json& c : take(a + "/controllers?limit=1000")["items"]) {
    take("/api/v1/controllers/" + std::to_string(c["id"].get<int>()));
  }
  take(a + "/evaluations");
  for (const Json& s : take(a + "/tuning-sessions?limit=1000")["items"]) {
    take("/api/v1/tuning-sessions/" + std::to_string(s["id"].get<int>()));
  }
  for (const int id : references) {
    take("/api/v1/references/" + std::to_string(id));
    take("/api/v1/references/" + std::to_string(id) + "/signals");
  }
  return out;
}

void expect_same_answers(const std::map<std::string, Json>& expected, const std::map<std::string, Json>& actual,
                         const std::string& target) {
  ASSERT_EQ(expected.size(), actual.size()) << target;
  for (const auto& [path, body] : expected) {
    const auto it = actual.find(path);
    ASSERT_NE(it, actual.end()) << target << ": " << path;
    EXPECT_EQ(body, it->second) << target << ": " << path << " differs: " << Json::diff(body, it->second).dump();
  }
}

class ExportImportCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(make_temp_dir("export"));
    source_dir_ = new std::string(*dir_ + "/source");
    fs::create_directories(*source_dir_);
    Daemon d("--workers 2", *source_dir_);
    axis_ = id_of(d.post_json("/api/v1/axes", {{"name", "x \"stage\" ünïcode"}, {"preset", "dai-double-mass"}}));
    move_ = id_of(d.post_json("/api/v1/references", kMove));
    short_ = id_of(d.post_json("/api/v1/references", kShortMove));
    id_of(d.post_json("/api/v1/axes", {{"name", "other"}, {"preset", "feng-piezo"}}));  // not exported
    // A simulated trial and an uploaded lab trial whose samples a careless copy would damage.
    id_of(d.post_json("/api/v1/axes/" + std::to_string(axis_) + "/simulate", {{"reference_id", move_}}));
    const std::size_t n = body_json(d.get("/api/v1/references/" + std::to_string(move_)))["length"];
    Json e = Json::array(), y = Json::array(), u_ff = Json::array(), u_fb = Json::array();
    for (std::size_t k = 0; k < n; ++k) {
      const double awkward[] = {-0.0, std::numeric_limits<double>::denorm_min(), 1e-310, 0.1 + 0.2, -1.0 / 3.0};
      e.push_back(awkward[k % 5] * (k % 7 == 0 ? 1.0 : 1e-6));
      y.push_back(1e-3 * std::sin(0.01 * static_cast<double>(k)));
      u_ff.push_back(k % 3 == 0 ? -0.0 : 0.25 * static_cast<double>(k));
      u_fb.push_back(std::nextafter(1.0, 2.0) * static_cast<double>(k % 11));
    }
    const auto lab = d.post_json("/api/v1/axes/" + std::to_string(axis_) + "/trials",
                                 {{"reference_id", move_}, {"signals", {{"e", e}, {"y", y}, {"u_ff", u_ff}, {"u_fb", u_fb}}}});
    EXPECT_EQ(lab->status, 201) << lab->body;
    // An ILC session run as a job, a controller fitted from it, evaluated on another reference.
    const int session = id_of(d.post_json("/api/v1/axes/" + std::to_string(axis_) + "/ilc-sessions", {{"reference_id", move_}}));
    wait_job(d, body_json(d.post_json("/api/v1/ilc-sessions/" + std::to_string(session) + "/run", {{"iterations", 2}}))["job_id"]);
    const Json fit = wait_job(d, id_of(d.post_json("/api/v1/jobs", {{"kind", "ff_fit"}, {"params", {{"ilc_session_id", session}}}})));
    const int controller = fit["result"]["controller_id"];
    wait_job(d, id_of(d.post_json("/api/v1/jobs", {{"kind", "evaluate"},
                                                   {"params", {{"controller_id", controller}, {"reference_ids", {short_}}}}})));
    // A tuning session one task in.
    const int tuning = id_of(d.post_json("/api/v1/axes/" + std::to_string(axis_) + "/tuning-sessions",
                                          {{"method", "basis"}, {"estimator", "least_squares"}}));
    const auto tuned = d.post_json("/api/v1/tuning-sessions/" + std::to_string(tuning) + "/run",
                                   {{"schedule", {{{"reference_id", move_}, {"iterations", 1}}}}});
    EXPECT_EQ(tuned->status, 202) << tuned->body;
    if (tuned->status == 202) wait_job(d, body_json(tuned)["job_id"].get<int>());
    source_answers_ = new std::map<std::string, Json>(answers(d, axis_, {move_, short_}));
    d.stop();
    archive_ = new std::string(*dir_ + "/axis.tar.gz");
    const CommandResult exported = run(fftuned() + " export --storage sqlite:" + shell_quoted(*source_dir_ + "/fftune.db") +
                             " --axis " + std::to_string(axis_) + " > " + shell_quoted(*archive_));
    EXPECT_EQ(exported.status, 0) << exported.output;
    export_output_ = new std::string(exported.output);
  }
  static void TearDownTestSuite() {
    std::error_code ignored;
    fs::remove_all(*dir_, ignored);
    delete dir_;
    delete source_dir_;
    delete archive_;
    delete source_answers_;
    delete export_output_;
  }

  /// Imports file into the SQLite file of a fresh directory; returns the directory.
  static std::string import_into_fresh_sqlite(const std::string& file, CommandResult& result) {
    const std::string target = make_temp_dir("import");
    result = run(fftuned() + " import --storage sqlite:" + shell_quoted(target + "/fftune.db") + " " + shell_quoted(file));
    return target;
  }

  static inline std::string* dir_ = nullptr;
  static inline std::string* source_dir_ = nullptr;
  static inline std::string* archive_ = nullptr;
  static inline std::string* export_output_ = nullptr;
  static inline std::map<std::string, Json>* source_answers_ = nullptr;
  static inline int axis_ = 0, move_ = 0, short_ = 0;
};

TEST_F(ExportImportCli, ExportWritesAGzipTarWithTheManifestFirst) {
  EXPECT_NE(export_output_->find("exported axis " + std::to_string(axis_)), std::string::npos) << *export_output_;
  const CommandResult listing = run("tar -tzf " + shell_quoted(*archive_));
  ASSERT_EQ(listing.status, 0) << listing.output;
  EXPECT_EQ(listing.output.rfind("manifest.json\n", 0), 0U) << listing.output;
  EXPECT_NE(listing.output.find("signals/000001.f64"), std::string::npos);
  // The manifest is plain JSON a lab can read with standard tools.
  const CommandResult manifest = run("tar -xzOf " + shell_quoted(*archive_) + " manifest.json");
  const Json m = Json::parse(manifest.output);
  EXPECT_EQ(m["format"], "fftune-axis-history");
  EXPECT_EQ(m["format_version"], "1.0");
  EXPECT_EQ(m["source_backend"], "sqlite");
  EXPECT_EQ(m["records"]["axis"]["id"], axis_);
  EXPECT_EQ(m["records"]["references"].size(), 2U);
  EXPECT_EQ(m["records"]["ilc_sessions"].size(), 1U);
  EXPECT_EQ(m["records"]["tuning_sessions"].size(), 1U);
  EXPECT_GE(m["records"]["jobs"].size(), 3U);
  // A signal file is the samples as little-endian float64: the first trial's e, checked by hand.
  const Json& e = m["records"]["trials"][0]["signals"][0];
  const CommandResult bytes = run("tar -xzOf " + shell_quoted(*archive_) + " " + e["file"].get<std::string>() + " | wc -c");
  EXPECT_EQ(std::stoll(bytes.output), e["length"].get<long long>() * e["channels"].get<long long>() * 8);
}

TEST_F(ExportImportCli, ImportIntoAnotherSqliteFileGivesTheSameAnswers) {
  CommandResult imported;
  const std::string target = import_into_fresh_sqlite(*archive_, imported);
  ASSERT_EQ(imported.status, 0) << imported.output;
  EXPECT_NE(imported.output.find("1 axis (1 new, 0 already there)"), std::string::npos) << imported.output;
  {
    Daemon d("", target);
    expect_same_answers(*source_answers_, answers(d, axis_, {move_, short_}), "sqlite target");
    // A record created after the import gets an id above the imported ones.
    EXPECT_GT(id_of(d.post_json("/api/v1/axes", {{"name", "new"}, {"preset", "dai-double-mass"}})), axis_);
    EXPECT_GT(id_of(d.post_json("/api/v1/references", kShortMove)), short_);
    d.stop();
  }
  // Importing the same file again writes nothing.
  const std::int64_t trials = sqlite_count(target + "/fftune.db", "trials");
  const CommandResult again = run(fftuned() + " import --storage sqlite:" + shell_quoted(target + "/fftune.db") + " - < " + shell_quoted(*archive_));
  EXPECT_EQ(again.status, 0) << again.output;
  EXPECT_NE(again.output.find("0 new"), std::string::npos) << again.output;
  EXPECT_EQ(again.output.find(" 1 new"), std::string::npos) << again.output;
  EXPECT_EQ(sqlite_count(target + "/fftune.db", "trials"), trials);
  fs::remove_all(target);
}

TEST_F(ExportImportCli, ImportIntoPostgresqlGivesTheSameAnswers) {
  if (test_postgres_server().empty()) GTEST_SKIP() << "FFTUNE_TEST_POSTGRES is not set (./fftune.sh pg-start prints one)";
  const PostgresSchema schema("export");
  const std::string url = schema.storage_url();
  const CommandResult imported = run(fftuned() + " import --storage " + shell_quoted(url) + " " + shell_quoted(*archive_));
  ASSERT_EQ(imported.status, 0) << imported.output;
  const std::string dir = make_temp_dir("pg-import");
  {
    Daemon d("--storage " + shell_quoted(url), dir);
    expect_same_answers(*source_answers_, answers(d, axis_, {move_, short_}), "postgresql target");
    EXPECT_GT(id_of(d.post_json("/api/v1/axes", {{"name", "new"}, {"preset", "dai-double-mass"}})), axis_);
    d.stop();
  }
  // And back from PostgreSQL to SQLite: the same answers again.
  const std::string again = dir + "/from-pg.tar.gz";
  const CommandResult exported = run(fftuned() + " export --storage " + shell_quoted(url) + " --axis " + std::to_string(axis_) +
                           " --output " + shell_quoted(again));
  ASSERT_EQ(exported.status, 0) << exported.output;
  CommandResult back;
  const std::string target = import_into_fresh_sqlite(again, back);
  ASSERT_EQ(back.status, 0) << back.output;
  {
    Daemon d("", target);
    expect_same_answers(*source_answers_, answers(d, axis_, {move_, short_}), "sqlite via postgresql");
    d.stop();
  }
  fs::remove_all(dir);
  fs::remove_all(target);
}

TEST_F(ExportImportCli, UnknownAxisIsAnError) {
  const CommandResult r = run(fftuned() + " export --storage sqlite:" + shell_quoted(*source_dir_ + "/fftune.db") +
                    " --axis 98765 --output " + shell_quoted(*dir_ + "/none.tar.gz"));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("there is no axis 98765"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(*dir_ + "/none.tar.gz"));
}

/// A copy of the archive, unpacked into dir/unpacked and packed again after edit(dir/unpacked).
std::string repacked(const std::string& archive, const std::string& dir, const std::string& name,
                     const std::string& edit) {
  const std::string unpacked = dir + "/" + name;
  fs::create_directories(unpacked);
  EXPECT_EQ(run("tar -xzf " + shell_quoted(archive) + " -C " + shell_quoted(unpacked)).status, 0);
  const CommandResult edited = run("cd " + shell_quoted(unpacked) + " && " + edit);
  EXPECT_EQ(edited.status, 0) << edited.output;
  const std::string out = dir + "/" + name + ".tar.gz";
  const CommandResult packed = run("tar -czf " + shell_quoted(out) + " -C " + shell_quoted(unpacked) + " manifest.json signals");
  EXPECT_EQ(packed.status, 0) << packed.output;
  return out;
}

TEST_F(ExportImportCli, HostileFilesAreRefusedNamingWhatIsWrongAndWriteNothing) {
  const std::string dir = make_temp_dir("hostile");
  const auto bytes = fs::file_size(*archive_);
  std::vector<std::pair<std::string, std::string>> cases;  // file, expected words
  // Truncated: cut at two thirds.
  const std::string truncated = dir + "/truncated.tar.gz";
  fs::copy_file(*archive_, truncated);
  fs::resize_file(truncated, bytes * 2 / 3);
  cases.emplace_back(truncated, "truncated");
  // Not an archive at all.
  const std::string text = dir + "/text.tar.gz";
  std::ofstream(text) << "axis,trial\n1,2\n";
  cases.emplace_back(text, "gzip-compressed tar");
  // A newer major format version.
  cases.emplace_back(repacked(*archive_, dir, "v2", "sed -i 's/\"format_version\": \"1.0\"/\"format_version\": \"2.0\"/' manifest.json"),
                     "format version 2.0 (newer than this fftuned, which reads 1.x); import it with a newer fftuned");
  // A signal the manifest names is missing.
  cases.emplace_back(repacked(*archive_, dir, "missing", "rm signals/000002.f64"),
                     "the manifest names signal file signals/000002.f64 (references[id " + std::to_string(move_) +
                         "].signals.velocity) but the archive has no such entry");
  // A signal of the wrong length.
  cases.emplace_back(repacked(*archive_, dir, "short", "truncate -s -8 signals/000003.f64"),
                     "signal file signals/000003.f64 (references[id " + std::to_string(move_) +
                         "].signals.acceleration) has ");
  // A sample changed: the SHA-256 in the manifest catches it.
  cases.emplace_back(repacked(*archive_, dir, "flipped",
                              "python3 -c \"import sys; b = bytearray(open(sys.argv[1], 'rb').read()); b[100] ^= 1; "
                              "open(sys.argv[1], 'wb').write(b)\" signals/000001.f64"),
                     "signal file signals/000001.f64 (references[id " + std::to_string(move_) +
                         "].signals.position) does not match its SHA-256");
  // A manifest field of the wrong type.
  cases.emplace_back(repacked(*archive_, dir, "badfield", "sed -i '0,/\"length\": [0-9]*/s//\"length\": \"many\"/' manifest.json"),
                     "].length: expected an integer, got string");
  for (const auto& [file, words] : cases) {
    CommandResult result;
    const std::string target = import_into_fresh_sqlite(file, result);
    EXPECT_EQ(result.status, 1) << file << ": " << result.output;
    EXPECT_NE(result.output.find(words), std::string::npos) << file << ": expected \"" << words << "\" in: " << result.output;
    EXPECT_NE(result.output.find("nothing was imported"), std::string::npos) << result.output;
    EXPECT_FALSE(fs::exists(target + "/fftune.db")) << file << ": the target was touched";
    fs::remove_all(target);
  }
  fs::remove_all(dir);
}

// Records the API would refuse are refused by import too, naming the record and field (issue 19:
// a trial whose "applied" nested 100 000 arrays imported and crashed GET /trials/1 on every
// restart; an unbuildable axis made GET /axes answer 400; bad statuses, negative sample times
// and a trial 30 x the sample limit imported).
TEST_F(ExportImportCli, RecordsTheApiWouldRefuseAreRefusedNamingThemAndWriteNothing) {
  const std::string dir = make_temp_dir("invalid");
  // edit: Python applied to the manifest's records r (json), as the archive holds them.
  const auto edited = [&](const std::string& name, const std::string& edit) {
    return repacked(*archive_, dir, name,
                    "python3 -c \"import json; m = json.load(open('manifest.json')); r = m['records']; " + edit +
                        "; json.dump(m, open('manifest.json', 'w'))\"");
  };
  const std::vector<std::pair<std::string, std::string>> cases = {
      {edited("deep", "r['trials'][0]['applied_json'] = '{\\\"a\\\": ' + '[' * 8000 + ']' * 8000 + '}'"), "applied_json: JSON nested deeper than 64 levels"},
      {edited("big_applied", "r['trials'][0]['applied_json'] = '{\\\"a\\\": \\\"' + 'x' * 20000 + '\\\"}'"), "applied_json: holds 20009 bytes, more than 16384"},
      {edited("preset", "r['axis']['definition_json'] = '{\\\"preset\\\": \\\"no-such\\\"}'"), "axis 1: definition_json.preset:"},
      {edited("order", "r['axis']['definition_json'] = json.dumps({'sample_time': 2e-4, 'plant': {'type': 'tf', 'num': [1], 'den': [1] + [0] * 5000 + [1]}, 'feedback': {'type': 'tf', 'num': [1], 'den': [1]}})"),
       "definition_json.plant"},
      {edited("status", "r['ilc_sessions'][0]['status'] = 'bogus'"), "status: 'bogus' is not one of"},
      {edited("negative", "r['references'][0]['sample_time_s'] = -1"), "sample_time_s: must lie between 1e-07 s and 10 s"},
      {edited("long", "r['trials'][0]['length'] = 30000000"), "length: 30000000 samples; the limit is 1"},
      {edited("job_kind", "r['jobs'][0]['kind'] = 'mine'"), "kind: 'mine' is not a job kind"},
      {edited("job_param", "p = json.loads(r['jobs'][0]['params_json']); p['term'] = ['snap']; r['jobs'][0]['params_json'] = json.dumps(p)"),
       "params.term: is not a field of a"},
  };
  for (const auto& [file, words] : cases) {
    CommandResult result;
    const std::string target = import_into_fresh_sqlite(file, result);
    EXPECT_EQ(result.status, 1) << file << ": " << result.output;
    EXPECT_NE(result.output.find(words), std::string::npos) << file << ": expected \"" << words << "\" in: " << result.output.substr(0, 600);
    EXPECT_NE(result.output.find("nothing was imported"), std::string::npos) << result.output.substr(0, 600);
    EXPECT_FALSE(fs::exists(target + "/fftune.db")) << file << ": the target was touched";
    fs::remove_all(target);
  }
  fs::remove_all(dir);
}

TEST_F(ExportImportCli, AConflictingTargetIsRefusedAndKeptAsItWas) {
  const std::string target = make_temp_dir("conflict");
  {
    Daemon d("", target);  // its axis 1 is another axis than the file's
    id_of(d.post_json("/api/v1/axes", {{"name", "someone else's"}, {"preset", "feng-piezo"}}));
    d.stop();
  }
  ASSERT_EQ(axis_, 1);
  const CommandResult r = run(fftuned() + " import --storage sqlite:" + shell_quoted(target + "/fftune.db") + " " + shell_quoted(*archive_));
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("axis 1 exists in the target with different content (name differs); nothing was imported"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(sqlite_count(target + "/fftune.db", "axes"), 1);
  EXPECT_EQ(sqlite_count(target + "/fftune.db", "references_"), 0);
  EXPECT_EQ(sqlite_count(target + "/fftune.db", "trials"), 0);
  fs::remove_all(target);
}

}  // namespace
}  // namespace fftune::testing
