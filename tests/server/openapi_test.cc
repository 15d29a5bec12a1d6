// The OpenAPI document (GET /api/v1/openapi.json) against the router it describes and against
// real traffic of a running fftuned:
//  - the (method, path pattern) pairs of the document are exactly the router's (register_all, the
//    same registration main() uses), both ways, naming the differences;
//  - every $ref resolves, every {param} of a path is declared as a path parameter, every
//    operation has its success and its error responses, schemas use only keywords the oracle
//    (json_schema_check.h) checks;
//  - every job kind has its params and result schemas, and POST /api/v1/jobs and the Job schema
//    are the oneOf over them;
//  - real answers (axes, references, trials, sessions, jobs, controllers, comparisons, problems)
//    match the document's schema for their endpoint and status; every finished job of every API
//    test is checked against its kind's result schema by the fixture (daemon_fixture.cc);
//  - the params schemas agree with validation: the minimal params each schema requires are
//    accepted, a missing required field is a 400 naming it, and an unknown param is treated as the
//    schema says (accepted: no kind rejects unknown params today).
#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "server/api/api.h"
#include "server/jobs/job_runner.h"
#include "tests/server/daemon_fixture.h"
#include "tests/server/json_schema_check.h"

namespace fftune::testing {
namespace {

constexpr const char* kMethods[] = {"get", "put", "post", "delete", "options", "head", "patch", "trace"};

const Json kReference = {{"name", "short move"}, {"sample_time", 2e-4}, {"kind", "fourth_order"}, {"distance", 0.01},
                         {"velocity", 0.2},      {"acceleration", 10.0}, {"jerk", 2000.0},     {"snap", 6e6},
                         {"lead_in", 0.005},     {"dwell", 0.02}};

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

/// The routes as the daemon registers them: an in-process register_all on a throwaway database.
std::set<std::pair<std::string, std::string>> router_routes(std::map<std::pair<std::string, std::string>, std::string>* summaries,
                                                            std::set<std::string>* kinds) {
  std::set<std::pair<std::string, std::string>> out;
  with_registrations([&](const server::JobRunner& jobs, const server::Router& router) {
    for (const server::Route& r : router.routes()) {
      out.insert({lower(r.method), r.pattern});
      if (summaries) (*summaries)[{lower(r.method), r.pattern}] = r.summary;
    }
    if (kinds)
      for (const auto& [name, _] : jobs.kinds()) kinds->insert(name);
  });
  return out;
}

std::vector<std::string> path_template_names(const std::string& pattern) {
  std::vector<std::string> names;
  for (std::size_t at = pattern.find('{'); at != std::string::npos; at = pattern.find('{', at + 1))
    names.push_back(pattern.substr(at + 1, pattern.find('}', at) - at - 1));
  return names;
}

class OpenApi : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    daemon_ = new Daemon("--workers 1");
    const auto r = daemon_->get("/api/v1/openapi.json");
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 200) << r->body.substr(0, 300);
    doc_ = new Json(Json::parse(r->body));
    check_ = new SchemaCheck(*doc_);
  }
  static void TearDownTestSuite() {
    delete check_;
    delete doc_;
    delete daemon_;
    check_ = nullptr;
    doc_ = nullptr;
    daemon_ = nullptr;
  }
  static Daemon* daemon_;
  static Json* doc_;
  static SchemaCheck* check_;
  const Daemon& d() const { return *daemon_; }
  const Json& doc() const { return *doc_; }

  /// A $ref'd object (parameter, response) resolved; anything else as it is.
  const Json& deref(const Json& j) const {
    if (j.is_object() && j.contains("$ref")) {
      const Json* target = check_->resolve(j["$ref"]);
      EXPECT_NE(target, nullptr) << j["$ref"];
      if (target) return *target;
    }
    return j;
  }

  /// Fails unless `body` (JSON) matches the document's schema for that endpoint, status and
  /// content type; returns the body.
  Json expect_documented(const std::string& method, const std::string& pattern, const httplib::Result& r,
                         const std::string& content_type = "application/json") const {
    if (!r) {
      ADD_FAILURE() << method << " " << pattern << ": no response";
      return Json();
    }
    const std::string where = method + " " + pattern + " → " + std::to_string(r->status);
    const Json& op = doc()["paths"].value(pattern, Json::object()).value(lower(method), Json());
    if (op.is_null()) {
      ADD_FAILURE() << where << ": not in the document";
      return Json();
    }
    const std::string status = std::to_string(r->status);
    if (!op["responses"].contains(status)) {
      ADD_FAILURE() << where << ": the document lists no " << status << " response for it: " << r->body.substr(0, 300);
      return Json();
    }
    const Json& response = deref(op["responses"][status]);
    const std::string got_type = r->get_header_value("Content-Type");
    EXPECT_EQ(got_type.substr(0, got_type.find(';')), content_type) << where;
    if (!response.contains("content") || !response["content"].contains(content_type)) {
      ADD_FAILURE() << where << ": the document has no " << content_type << " content for it";
      return Json();
    }
    Json body;
    try {
      body = Json::parse(r->body);
    } catch (const std::exception& e) {
      ADD_FAILURE() << where << ": not JSON: " << r->body.substr(0, 200);
      return Json();
    }
    for (const std::string& p : check_->check(body, response["content"][content_type]["schema"], "$"))
      ADD_FAILURE() << where << ": " << p;
    return body;
  }

  std::int64_t wait_for_job(std::int64_t id) const {
    const Json j = body_json(d().get("/api/v1/jobs/" + std::to_string(id) + "?wait=60"));
    EXPECT_EQ(j.value("status", ""), "succeeded") << j.dump().substr(0, 400);
    return id;
  }
};

Daemon* OpenApi::daemon_ = nullptr;
Json* OpenApi::doc_ = nullptr;
SchemaCheck* OpenApi::check_ = nullptr;

TEST_F(OpenApi, IsOpenApi31WithTheDaemonsVersion) {
  EXPECT_EQ(doc().value("openapi", ""), "3.1.0");
  EXPECT_EQ(doc()["info"].value("version", ""), body_json(d().get("/api/v1/health"))["version"]);
  EXPECT_EQ(body_json(d().get("/openapi.json")), doc()) << "the root alias serves another document";
}

TEST_F(OpenApi, NamesExactlyTheRoutersEndpoints) {
  std::map<std::pair<std::string, std::string>, std::string> summaries;
  const auto routes = router_routes(&summaries, nullptr);
  std::set<std::pair<std::string, std::string>> documented;
  for (const auto& [pattern, item] : doc()["paths"].items())
    for (const char* m : kMethods)
      if (item.contains(m)) documented.insert({m, pattern});
  for (const auto& [method, pattern] : routes)
    if (!documented.count({method, pattern}))
      ADD_FAILURE() << "the router has " << upper(method) << " " << pattern
                    << " but the document does not: describe it in server/api/openapi/paths.json";
  for (const auto& [method, pattern] : documented)
    if (!routes.count({method, pattern}))
      ADD_FAILURE() << "the document names " << upper(method) << " " << pattern << " but the router has no such endpoint";
  for (const auto& [key, summary] : summaries) {
    if (!documented.count(key)) continue;
    EXPECT_EQ(doc()["paths"][key.second][key.first].value("summary", ""), summary) << "the summary is the router's";
  }
  EXPECT_GE(routes.size(), 60u);
  std::cout << "[ endpoints ] " << routes.size() << " in the router, " << documented.size() << " in the document\n";
}

TEST_F(OpenApi, EveryReferenceResolves) {
  std::vector<std::string> broken;
  std::function<void(const Json&, const std::string&)> walk = [&](const Json& j, const std::string& where) {
    if (j.is_object()) {
      for (const auto& [k, v] : j.items()) {
        if (k == "$ref" && v.is_string() && !check_->resolve(v)) broken.push_back(where + ": " + v.get<std::string>());
        walk(v, where + "/" + k);
      }
    } else if (j.is_array()) {
      for (std::size_t i = 0; i < j.size(); ++i) walk(j[i], where + "/" + std::to_string(i));
    }
  };
  walk(doc(), "#");
  for (const auto& b : broken) ADD_FAILURE() << "unresolved $ref at " << b;
  // the discriminator mappings point at schemas too
  for (const auto& [name, schema] : doc()["components"]["schemas"].items()) {
    if (!schema.contains("discriminator")) continue;
    const Json mapping = schema["discriminator"].value("mapping", Json::object());
    for (const auto& [value, ref] : mapping.items()) EXPECT_NE(check_->resolve(ref), nullptr) << name << " maps " << value << " to " << ref;
  }
}

TEST_F(OpenApi, EveryPathTemplateIsADeclaredPathParameter) {
  for (const auto& [pattern, item] : doc()["paths"].items()) {
    std::vector<std::string> names = path_template_names(pattern);
    for (const char* m : kMethods) {
      if (!item.contains(m)) continue;
      std::map<std::string, Json> declared;  // path parameters: path level, overridden by operation level
      for (const Json* list : {&item, &item[m]})
        for (const auto& p : list->value("parameters", Json::array())) {
          const Json& param = deref(p);
          if (param.value("in", "") == "path") declared[param.value("name", "")] = param;
        }
      for (const auto& n : names) {
        ASSERT_TRUE(declared.count(n)) << upper(m) << " " << pattern << ": {" << n << "} is not declared as a path parameter";
        EXPECT_TRUE(declared[n].value("required", false)) << upper(m) << " " << pattern << ": path parameter " << n << " must be required";
        EXPECT_TRUE(declared[n].contains("schema")) << upper(m) << " " << pattern << ": " << n << " has no schema";
      }
      for (const auto& [n, _] : declared)
        EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << upper(m) << " " << pattern << " declares path parameter " << n
                                                                         << " that the path does not have";
    }
  }
}

TEST_F(OpenApi, EveryOperationHasItsSuccessAndErrorResponses) {
  std::set<std::string> operation_ids;
  const bool secured_by_default = !doc().value("security", Json::array()).empty();
  for (const auto& [pattern, item] : doc()["paths"].items()) {
    for (const char* m : kMethods) {
      if (!item.contains(m)) continue;
      const Json& op = item[m];
      const std::string where = upper(m) + " " + pattern;
      EXPECT_TRUE(operation_ids.insert(op.value("operationId", "")).second) << where << ": operationId repeats";
      ASSERT_TRUE(op.contains("responses") && !op["responses"].empty()) << where << ": no responses";
      const Json& responses = op["responses"];
      bool success = false;
      for (const auto& [status, _] : responses.items()) success = success || status[0] == '2' || status[0] == '3';
      EXPECT_TRUE(success || op.value("x-fallback", false)) << where << ": no success response";
      for (const char* status : {"500", "503"}) EXPECT_TRUE(responses.contains(status)) << where << ": no " << status;
      const bool secured = op.contains("security") ? !op["security"].empty() : secured_by_default;
      bool page = false;
      for (const auto& [status, r] : responses.items()) page = page || deref(r).value("content", Json::object()).contains("text/html");
      if (secured) {
        for (const char* status : {page ? "303" : "401", "403"}) EXPECT_TRUE(responses.contains(status)) << where << ": secured but no " << status;
      }
      if (!path_template_names(pattern).empty()) {
        EXPECT_TRUE(responses.contains("404")) << where << ": a path parameter but no 404";
      }
      if (op.contains("requestBody") && deref(op["requestBody"])["content"].contains("application/json")) {
        EXPECT_TRUE(responses.contains("400")) << where << ": a JSON body but no 400";
        EXPECT_TRUE(responses.contains("413")) << where << ": a body but no 413";
      }
      // Errors of the API are problem+json, of the report pages HTML.
      for (const auto& [status, r] : responses.items()) {
        if (status[0] != '4' && status[0] != '5') continue;
        const Json& response = deref(r);
        ASSERT_TRUE(response.contains("content")) << where << " " << status << ": no content";
        if (response["content"].contains("application/problem+json")) {
          EXPECT_EQ(response["content"]["application/problem+json"]["schema"].value("$ref", ""), "#/components/schemas/Problem") << where << " " << status;
        } else {
          EXPECT_TRUE(response["content"].contains("text/html")) << where << " " << status << ": neither problem+json nor an HTML page";
        }
      }
    }
  }
}

TEST_F(OpenApi, SchemasUseOnlyKeywordsTheOracleChecks) {
  std::vector<std::string> unknown;
  auto add = [&](const Json& schema, const std::string& where) {
    for (auto& u : SchemaCheck::unknown_keywords(schema, where)) unknown.push_back(std::move(u));
  };
  for (const auto& [name, schema] : doc()["components"]["schemas"].items()) add(schema, "schemas." + name);
  const Json parameters = doc()["components"].value("parameters", Json::object());
  for (const auto& [name, p] : parameters.items()) add(p["schema"], "parameters." + name);
  auto content_schemas = [&](const Json& holder, const std::string& where) {
    const Json content = holder.value("content", Json::object());
    for (const auto& [type, media] : content.items())
      if (media.contains("schema")) add(media["schema"], where + " " + type);
  };
  const Json responses = doc()["components"].value("responses", Json::object());
  for (const auto& [name, r] : responses.items()) content_schemas(r, "responses." + name);
  for (const auto& [pattern, item] : doc()["paths"].items())
    for (const char* m : kMethods) {
      if (!item.contains(m)) continue;
      for (const Json* list : {&item, &item[m]})
        for (const auto& p : list->value("parameters", Json::array()))
          if (p.contains("schema")) add(p["schema"], pattern + " " + m + " parameter " + p.value("name", ""));
      if (item[m].contains("requestBody")) content_schemas(item[m]["requestBody"], pattern + " " + m + " body");
      for (const auto& [status, r] : item[m]["responses"].items()) content_schemas(r, pattern + " " + m + " " + status);
    }
  for (const auto& u : unknown) ADD_FAILURE() << "a keyword the oracle does not check: " << u;
}

TEST_F(OpenApi, EveryJobKindHasItsParamsAndResultSchemas) {
  std::set<std::string> registered;
  router_routes(nullptr, &registered);
  const Json kinds = body_json(d().get("/api/v1/jobs/kinds"));
  std::set<std::string> listed;
  const Json& schemas = doc()["components"]["schemas"];
  for (const auto& k : kinds["items"]) {
    const std::string name = k["kind"];
    listed.insert(name);
    for (const char* prefix : {"JobParams_", "JobResult_", "JobRequest_", "Job_"})
      ASSERT_TRUE(schemas.contains(prefix + name)) << "no " << prefix << name << " in the document";
    Json params = schemas["JobParams_" + name], result = schemas["JobResult_" + name];
    params.erase("title");
    result.erase("title");
    EXPECT_EQ(params, k["params_schema"]) << name << ": the document and GET /api/v1/jobs/kinds disagree";
    EXPECT_EQ(result, k["result_schema"]) << name << ": the document and GET /api/v1/jobs/kinds disagree";
    EXPECT_EQ(params.value("type", ""), "object") << name;
    EXPECT_TRUE(params.contains("properties") && !params["properties"].empty()) << name << ": params without properties";
    EXPECT_TRUE(params.contains("required") || params.contains("anyOf")) << name << ": nothing required";
    for (const auto& [prop, s] : params["properties"].items())
      EXPECT_TRUE(s.contains("description") || s.contains("$ref") || prop.ends_with("_id")) << name << ".params." << prop << ": no description";
    EXPECT_EQ(result.value("type", ""), "object") << name;
    EXPECT_FALSE(result.value("additionalProperties", true)) << name << ": the result schema must list every field";
    EXPECT_TRUE(result.contains("x-signals") && result["x-signals"].is_array()) << name << ": result_schema names no signals (x-signals)";
    const auto in = [&](const char* schema, const std::string& ref) {
      for (const auto& alt : schemas[schema]["oneOf"])
        if (alt.value("$ref", "") == ref) return true;
      return false;
    };
    EXPECT_TRUE(in("JobRequest", "#/components/schemas/JobRequest_" + name)) << name << " is not in POST /api/v1/jobs's oneOf";
    EXPECT_TRUE(in("Job", "#/components/schemas/Job_" + name)) << name << " is not in the Job schema's oneOf";
    EXPECT_EQ(schemas["JobRequest"]["discriminator"]["mapping"].value(name, ""), "#/components/schemas/JobRequest_" + name);
  }
  EXPECT_EQ(listed, registered) << "GET /api/v1/jobs/kinds and the registry disagree";
  EXPECT_EQ(schemas["JobRequest"]["oneOf"].size(), registered.size());
  EXPECT_EQ(schemas["Job"]["oneOf"].size(), registered.size());
  EXPECT_GE(registered.size(), 13u);
  std::cout << "[ kinds ] " << registered.size() << " job kinds documented\n";
}

// The job check every API test runs (daemon_fixture.cc) is not a check that cannot fail.
TEST_F(OpenApi, TheFixturesJobCheckFailsOnAResultOutsideItsSchema) {
  EXPECT_NONFATAL_FAILURE(daemon_->check_job(Json{{"id", 900000001}, {"kind", "wvtf"}, {"status", "succeeded"},
                                                  {"result", {{"window", 64}, {"rule", "r"}, {"plots", Json::array({"wvtf"})}, {"frequency_bins", 65}}}}),
                          "missing required property \"alpha_segments\"");
  EXPECT_NONFATAL_FAILURE(
      daemon_->check_job(Json{{"id", 900000002}, {"kind", "evaluate"}, {"status", "succeeded"}, {"signals", Json::array({"no_such_signal"})},
                              {"result", {{"controller_id", 1}, {"evaluations", Json::array()}, {"plots", Json::array({"errors"})}}}}),
      "'no_such_signal' is not among the kind's x-signals");
  EXPECT_NONFATAL_FAILURE(
      daemon_->check_job(Json{{"id", 900000003}, {"kind", "evaluate"}, {"status", "succeeded"},
                              {"result", {{"controller_id", 1}, {"evaluations", Json::array()}, {"plots", Json::array({"errors"})}, {"extra", 1}}}}),
      "result.extra: not a property the schema describes");
}

// ---- real traffic ------------------------------------------------------------------------------

TEST_F(OpenApi, RealAnswersMatchTheDocument) {
  expect_documented("GET", "/api/v1/health", d().get("/api/v1/health"));
  expect_documented("GET", "/api/v1/presets", d().get("/api/v1/presets"));
  expect_documented("GET", "/api/v1/jobs/kinds", d().get("/api/v1/jobs/kinds"));
  expect_documented("GET", "/api/v1/me", d().get("/api/v1/me"));
  const Json token = expect_documented("POST", "/api/v1/tokens", d().post_json("/api/v1/tokens", {{"user", "ada"}, {"role", "read"}, {"valid_days", 30}}));
  expect_documented("GET", "/api/v1/tokens", d().get("/api/v1/tokens"));
  expect_documented("DELETE", "/api/v1/tokens/{key_id}", d().del("/api/v1/tokens/" + token.value("key_id", std::string("x"))));

  const Json axis = expect_documented("POST", "/api/v1/axes", d().post_json("/api/v1/axes", {{"name", "x"}, {"preset", "dai-double-mass"}}));
  const std::string a = "/api/v1/axes/" + std::to_string(axis["id"].get<int>());
  expect_documented("POST", "/api/v1/axes",
                    d().post_json("/api/v1/axes", Json::parse(R"({"name":"rigid","sample_time":1e-3,
                      "plant":{"type":"tf","domain":"s","num":[1],"den":[2,0,0],"delay_s":5e-4,"pade_order":2},
                      "feedback":{"type":"zpk","zeros":[[0.95,0]],"poles":[[0.5,0]],"gain":4000},
                      "structure":"parallel","simulator":{"noise_std":1e-7,"seed":3},"units":{"input":"N","output":"m"}})")));
  expect_documented("POST", "/api/v1/axes", d().post_json("/api/v1/axes", Json::parse(R"({"name":"pkm","preset":"bristow-pkm"})")));
  expect_documented("GET", "/api/v1/axes", d().get("/api/v1/axes"));
  expect_documented("GET", "/api/v1/axes/{id}", d().get(a));
  expect_documented("PATCH", "/api/v1/axes/{id}", d().patch_json(a, {{"name", "x stage"}}));

  const Json ref = expect_documented("POST", "/api/v1/references", d().post_json("/api/v1/references", kReference));
  const std::string ref_id = std::to_string(ref["id"].get<int>());
  expect_documented("POST", "/api/v1/references",
                    d().post_json("/api/v1/references", {{"name", "star"}, {"sample_time", 2.5e-4}, {"kind", "star"}}));
  expect_documented("GET", "/api/v1/references", d().get("/api/v1/references"));
  expect_documented("GET", "/api/v1/references/{id}", d().get("/api/v1/references/" + ref_id));
  const Json signals = expect_documented("GET", "/api/v1/references/{id}/signals", d().get("/api/v1/references/" + ref_id + "/signals"));

  const Json trial = expect_documented("POST", "/api/v1/axes/{id}/simulate", d().post_json(a + "/simulate", {{"reference_id", ref["id"]}}));
  const std::string t = "/api/v1/trials/" + std::to_string(trial["id"].get<int>());
  std::vector<double> e(signals["length"].get<std::size_t>(), 1e-6);
  expect_documented("POST", "/api/v1/axes/{id}/trials",
                    d().post_json(a + "/trials", {{"reference_id", ref["id"]}, {"signals", {{"e", e}}}, {"applied", {{"run", "7"}}}}));
  expect_documented("GET", "/api/v1/trials/{id}", d().get(t));
  expect_documented("GET", "/api/v1/trials/{id}/signals", d().get(t + "/signals"));
  expect_documented("GET", "/api/v1/axes/{id}/trials", d().get(a + "/trials"));

  const Json session = expect_documented("POST", "/api/v1/axes/{id}/ilc-sessions", d().post_json(a + "/ilc-sessions", {{"reference_id", ref["id"]}}));
  const std::string s = "/api/v1/ilc-sessions/" + std::to_string(session["id"].get<int>());
  const Json handle = expect_documented("POST", "/api/v1/ilc-sessions/{id}/run", d().post_json(s + "/run", {{"iterations", 3}}));
  const std::string job = "/api/v1/jobs/" + std::to_string(wait_for_job(handle["job_id"]));
  expect_documented("GET", "/api/v1/jobs/{id}", d().get(job));
  expect_documented("GET", "/api/v1/ilc-sessions/{id}", d().get(s));
  expect_documented("GET", "/api/v1/ilc-sessions/{id}/feedforward", d().get(s + "/feedforward"));
  expect_documented("GET", "/api/v1/axes/{id}/ilc-sessions", d().get(a + "/ilc-sessions"));

  const Json fit = expect_documented("POST", "/api/v1/jobs",
                                     d().post_json("/api/v1/jobs", {{"kind", "ff_fit"}, {"params", {{"ilc_session_id", session["id"]}}}}));
  wait_for_job(fit["id"]);
  const Json fitted = expect_documented("GET", "/api/v1/jobs/{id}", d().get("/api/v1/jobs/" + std::to_string(fit["id"].get<int>())));
  ASSERT_FALSE(fitted["signals"].empty());
  expect_documented("GET", "/api/v1/jobs/{id}/signals/{name}",
                    d().get("/api/v1/jobs/" + std::to_string(fit["id"].get<int>()) + "/signals/" + fitted["signals"][0].get<std::string>()));
  const std::string c = std::to_string(fitted["result"]["controller_id"].get<int>());
  expect_documented("GET", "/api/v1/controllers/{id}", d().get("/api/v1/controllers/" + c));
  expect_documented("POST", "/api/v1/controllers/{id}/feedforward", d().post_json("/api/v1/controllers/" + c + "/feedforward", {{"reference_id", ref["id"]}}));
  const Json evaluate = body_json(d().post_json("/api/v1/jobs", {{"kind", "evaluate"}, {"params", {{"controller_id", std::stoi(c)}, {"reference_ids", {ref["id"]}}}}}));
  wait_for_job(evaluate["id"]);
  expect_documented("GET", "/api/v1/axes/{id}/evaluations", d().get(a + "/evaluations"));

  const Json tuning = expect_documented("POST", "/api/v1/axes/{id}/tuning-sessions", d().post_json(a + "/tuning-sessions", Json::object()));
  const std::string ts = "/api/v1/tuning-sessions/" + std::to_string(tuning["id"].get<int>());
  const Json run = expect_documented("POST", "/api/v1/tuning-sessions/{id}/run", d().post_json(ts + "/run", {{"reference_id", ref["id"]}, {"iterations", 2}}));
  wait_for_job(run["job_id"]);
  expect_documented("GET", "/api/v1/tuning-sessions/{id}", d().get(ts));
  expect_documented("GET", "/api/v1/tuning-sessions/{id}/feedforward", d().get(ts + "/feedforward?reference_id=" + ref_id));
  const Json tuned = expect_documented("POST", "/api/v1/tuning-sessions/{id}/controller", d().post_json(ts + "/controller", Json::object()));
  expect_documented("GET", "/api/v1/axes/{id}/tuning-sessions", d().get(a + "/tuning-sessions"));
  expect_documented("GET", "/api/v1/axes/{id}/controllers", d().get(a + "/controllers"));
  expect_documented("GET", "/api/v1/compare", d().get("/api/v1/compare?controllers=" + c + "," + std::to_string(tuned["id"].get<int>()) + "&references=" + ref_id));
  expect_documented("GET", "/api/v1/jobs", d().get("/api/v1/jobs"));

  // errors
  expect_documented("GET", "/api/v1/axes/{id}", d().get("/api/v1/axes/99999"), "application/problem+json");
  expect_documented("POST", "/api/v1/axes", d().post_json("/api/v1/axes", Json::object()), "application/problem+json");
  expect_documented("POST", "/api/v1/jobs", d().post_json("/api/v1/jobs", {{"kind", "no_such_kind"}}), "application/problem+json");
  expect_documented("GET", "/api/v1/jobs/{id}", d().get(job + "?wait=-1"), "application/problem+json");
}

// Every operation, asked without a token of a daemon that wants tokens: a public one (security
// []) answers as it would anyway, a secured one 401 (a page: 303 to the login form) — each answer
// one the document lists, a 401 in the document's problem form.
TEST(OpenApiSecurity, TheDocumentsSecurityIsWhatTheGuardDoes) {
  Daemon d("--auth on");
  const Json doc = body_json(d.get("/api/v1/openapi.json"));
  ASSERT_TRUE(doc.contains("paths"));
  const SchemaCheck check(doc);
  const bool secured_by_default = !doc.value("security", Json::array()).empty();
  httplib::Client c("127.0.0.1", d.port());
  int asked = 0;
  for (const auto& [pattern, item] : doc["paths"].items()) {
    std::string path = pattern;
    for (std::size_t at = path.find('{'); at != std::string::npos; at = path.find('{')) path.replace(at, path.find('}', at) - at + 1, "1");
    for (const char* m : kMethods) {
      if (!item.contains(m)) continue;
      const Json& op = item[m];
      const bool secured = op.contains("security") ? !op["security"].empty() : secured_by_default;
      const std::string method = upper(m);
      if (!secured && method != "GET") continue;  // a public POST would do something (log in, out)
      httplib::Result r = method == "GET"      ? c.Get(path.c_str())
                          : method == "POST"   ? c.Post(path.c_str(), "{}", "application/json")
                          : method == "PATCH"  ? c.Patch(path.c_str(), "{}", "application/json")
                                               : c.Delete(path.c_str());
      ASSERT_TRUE(r) << method << " " << path;
      ++asked;
      const std::string status = std::to_string(r->status);
      EXPECT_TRUE(op["responses"].contains(status)) << method << " " << pattern << " answered " << status << ", which the document does not list";
      if (!secured) {
        EXPECT_NE(r->status, 401) << method << " " << pattern << " is public in the document but asked for a token";
        continue;
      }
      const bool page = r->status == 303;
      if (page) {
        EXPECT_EQ(r->get_header_value("Location").rfind("/login", 0), 0u) << method << " " << pattern;
      } else {
        EXPECT_EQ(r->status, 401) << method << " " << pattern << " is secured in the document but answered without a token";
        if (r->status == 401) {
          EXPECT_FALSE(r->get_header_value("WWW-Authenticate").empty()) << method << " " << pattern;
          for (const auto& p : check.check(Json::parse(r->body), Json{{"$ref", "#/components/schemas/Problem"}})) ADD_FAILURE() << pattern << ": " << p;
        }
      }
    }
  }
  EXPECT_GE(asked, 60);
}

// ---- params schemas against validation ---------------------------------------------------------

class OpenApiParams : public OpenApi {
 protected:
  /// Records every kind can name, made fresh for each use where a kind consumes its record.
  struct Records {
    int axis = 0, reference = 0, trial = 0, controller = 0, ilc_session = 0;
  };

  Records make_records() const {
    Records r;
    r.axis = body_json(d().post_json("/api/v1/axes", {{"name", "params"}, {"preset", "dai-double-mass"}}))["id"];
    r.reference = body_json(d().post_json("/api/v1/references", kReference))["id"];
    r.trial = body_json(d().post_json("/api/v1/axes/" + std::to_string(r.axis) + "/simulate", {{"reference_id", r.reference}}))["id"];
    r.ilc_session = body_json(d().post_json("/api/v1/axes/" + std::to_string(r.axis) + "/ilc-sessions", {{"reference_id", r.reference}}))["id"];
    const Json fit = body_json(d().post_json("/api/v1/jobs", {{"kind", "ff_fit"},
                                                              {"params", {{"axis_id", r.axis}, {"reference_id", r.reference},
                                                                          {"target", std::vector<double>(body_json(d().get("/api/v1/references/" + std::to_string(r.reference)))["length"].get<std::size_t>(), 1.0)}}}}));
    r.controller = body_json(d().get("/api/v1/jobs/" + std::to_string(fit["id"].get<int>()) + "?wait=60"))["result"]["controller_id"];
    return r;
  }

  /// The id a params property names, for a kind.
  std::optional<Json> id_for(const std::string& kind, const std::string& property, const Records& r) const {
    if (property == "axis_id") return r.axis;
    if (property == "reference_id") return r.reference;
    if (property == "reference_ids" || property == "evaluate_reference_ids") return Json::array({r.reference});
    if (property == "trial_id") return r.trial;
    if (property == "controller_id" || property == "base_controller_id") return r.controller;
    if (property == "ilc_session_id") return r.ilc_session;
    if (property == "session_id") {
      const std::string axis = "/api/v1/axes/" + std::to_string(r.axis);
      // each run consumes its session's waiting state: a fresh session every time
      if (kind == "ilc_run") return body_json(d().post_json(axis + "/ilc-sessions", {{"reference_id", r.reference}}))["id"];
      if (kind == "tuning_run") return body_json(d().post_json(axis + "/tuning-sessions", Json::object()))["id"];
    }
    return std::nullopt;
  }

  /// A value a schema accepts: examples, default, enum, const, then the type's bounds.
  Json value_for(const Json& s, const std::string& kind, const std::string& property, const Records& r) const {
    if (auto id = id_for(kind, property, r)) return *id;
    const Json& schema = s.contains("$ref") ? deref(s) : s;
    if (schema.contains("examples")) return schema["examples"][0];
    if (schema.contains("default")) return schema["default"];
    if (schema.contains("const")) return schema["const"];
    if (schema.contains("enum")) return schema["enum"][0];
    const std::string type = schema.value("type", Json("object")).is_string() ? schema.value("type", "object") : schema["type"][0].get<std::string>();
    if (type == "integer") return std::max<std::int64_t>(schema.value("minimum", std::int64_t{1}), 1);
    if (type == "number") return schema.contains("exclusiveMinimum") ? schema["exclusiveMinimum"].get<double>() + 1.0 : schema.value("minimum", 1.0);
    if (type == "boolean") return true;
    if (type == "string") return "x";
    if (type == "array") {
      Json a = Json::array();
      for (std::size_t i = 0; i < std::max<std::size_t>(1, schema.value("minItems", std::size_t{1})); ++i)
        a.push_back(value_for(schema.value("items", Json::object()), kind, "", r));
      return a;
    }
    Json o = Json::object();  // an object: its required properties
    for (const auto& req : schema.value("required", Json::array()))
      o[req.get<std::string>()] = value_for(schema["properties"][req.get<std::string>()], kind, req, r);
    return o;
  }

  /// The minimal params of a kind's schema: its required fields and those of its first anyOf form.
  Json minimal_params(const std::string& kind, const Json& schema, const Records& r) const {
    std::vector<std::string> required = schema.value("required", std::vector<std::string>{});
    if (schema.contains("anyOf"))
      for (const auto& n : schema["anyOf"][0].value("required", Json::array())) required.push_back(n);
    Json p = Json::object();
    for (const std::string& n : required) p[n] = value_for(schema["properties"][n], kind, n, r);
    return p;
  }

  /// The kinds as GET /api/v1/jobs/kinds lists them (at least the 13 there are today).
  Json kinds() const {
    const Json items = body_json(d().get("/api/v1/jobs/kinds"))["items"];
    EXPECT_GE(items.size(), 13u);
    return items;
  }

  /// Submits and cancels (the point is what validation says, not the run).
  httplib::Result submit(const std::string& kind, const Json& params) const {
    auto res = d().post_json("/api/v1/jobs", {{"kind", kind}, {"params", params}});
    if (res && res->status == 202) d().post_json("/api/v1/jobs/" + std::to_string(body_json(res)["id"].get<int>()) + "/cancel", Json::object());
    return res;
  }
};

TEST_F(OpenApiParams, TheMinimalParamsOfEachSchemaAreAccepted) {
  const Records r = make_records();
  for (const auto& k : kinds()) {
    const std::string kind = k["kind"];
    const Json params = minimal_params(kind, k["params_schema"], r);
    for (const auto& p : check_->check(params, k["params_schema"], "params")) ADD_FAILURE() << kind << ": the generated params break the schema: " << p;
    const auto res = submit(kind, params);
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 202) << kind << " refused the minimal params its schema names " << params.dump() << ": " << res->body;
  }
}

TEST_F(OpenApiParams, AMissingRequiredParamIsA400NamingIt) {
  const Records r = make_records();
  int checked = 0;
  for (const auto& k : kinds()) {
    const std::string kind = k["kind"];
    for (const auto& name : k["params_schema"].value("required", Json::array())) {
      ++checked;
      Json params = minimal_params(kind, k["params_schema"], r);
      params.erase(name.get<std::string>());
      EXPECT_FALSE(check_->check(params, k["params_schema"], "params").empty()) << kind << ": the schema accepts params without " << name;
      EXPECT_TRUE(is_problem(submit(kind, params), 400, "params." + name.get<std::string>())) << kind << " without " << name;
    }
  }
  EXPECT_GE(checked, 19) << "required params checked";
}

TEST_F(OpenApiParams, AnUnknownParamIsTreatedAsTheSchemaSays) {
  const Records r = make_records();
  for (const auto& k : kinds()) {
    const std::string kind = k["kind"];
    Json params = minimal_params(kind, k["params_schema"], r);
    params["no_such_param"] = 1;
    const bool closed = k["params_schema"].contains("additionalProperties") && k["params_schema"]["additionalProperties"] == false;
    EXPECT_EQ(check_->check(params, k["params_schema"], "params").empty(), !closed);
    const auto res = submit(kind, params);
    ASSERT_TRUE(res);
    // Today no kind rejects a param it does not know: the schemas leave additionalProperties open,
    // and this pins it — a kind that starts rejecting them must close its schema too.
    EXPECT_EQ(res->status, closed ? 400 : 202) << kind << ": " << res->body;
  }
}

}  // namespace
}  // namespace fftune::testing
