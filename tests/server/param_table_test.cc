// Typed job params (server/jobs/param_table.h) against the JSON Schema they generate, checked by
// the tests' own validator (json_schema_check.h) as the oracle: for every field of every ILC
// params table, probes at and around its bounds, of the wrong type and (for lists) of the wrong
// shape are accepted by parse() exactly when the schema accepts them; a refusal is a 400 naming
// "params.<field>"; an accepted value is what parse() stores; and the schema's default is what
// parse() gives for an absent field.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "server/http/problem.h"
#include "server/jobs/ff_params.h"
#include "server/jobs/ilc_params.h"
#include "server/json/enum_names.h"
#include "server/json/ilc_json.h"
#include "tests/server/json_schema_check.h"

namespace fftune::testing {
namespace {

using server::ApiError;
using server::Json;

/// Values to try for a field, from its schema: bounds, one step inside and outside each, zero,
/// a wrong type, and for lists an empty one, a long one and a bad element.
std::vector<Json> probes(const Json& s) {
  std::vector<Json> out = {Json("text"), Json(nullptr), Json(true), Json::object(), Json(0), Json(-1), Json(1), Json(2.5), Json(1e9)};
  for (const char* k : {"minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum"}) {
    if (!s.contains(k)) continue;
    const double b = s[k].get<double>();
    for (double d : {-1.0, -1e-9, 0.0, 1e-9, 1.0}) out.push_back(b + d * std::max(1.0, std::abs(b)));
    if (s.value("type", "") == "integer") out.push_back(static_cast<std::int64_t>(b));
  }
  if (s.value("type", "") == "array") {
    out = {Json::array(), Json::array({1.0}), Json::array({2, 3}), Json::array({0.5, -1.0}), Json::array({"x"}), Json(3.0),
           Json(std::vector<double>(51, 1.0)), Json::array({1.5})};
  }
  if (s.contains("enum")) {
    out = {Json("text"), Json(1), Json("REFERENCE"), Json("")};
    for (const auto& e : s["enum"]) out.push_back(e);
  }
  return out;
}

template <class P>
void check_table(const char* name, const server::ParamTable<P>& table) {
  const Json props = table.properties();
  const Json schema = {{"type", "object"}, {"properties", props}};
  const SchemaCheck oracle(schema);
  int accepted = 0, refused = 0;
  for (const auto& [field, s] : props.items()) {
    // The schema's default is what an absent field parses to.
    Json written = Json::object();
    table.write(table.parse(Json::object(), "params"), written);
    if (s.contains("default")) {
      EXPECT_EQ(written[field], s["default"]) << name << "." << field;
    }
    for (const Json& v : probes(s)) {
      const Json params = {{field, v}};
      const bool valid = oracle.check(params, schema).empty();
      try {
        const P parsed = table.parse(params, "params");
        EXPECT_TRUE(valid) << name << ": parse accepted " << field << " = " << v.dump() << ", which its schema refuses";
        Json back = Json::object();
        table.write(parsed, back);
        if (v.is_number()) {
          EXPECT_DOUBLE_EQ(back[field].template get<double>(), v.template get<double>()) << name << "." << field;
        } else if (s.contains("enum")) {
          // A name is written in its canonical form (iv → instrumental_variable), which reads
          // back as itself.
          Json again = Json::object();
          table.write(table.parse({{field, back[field]}}, "params"), again);
          EXPECT_EQ(again[field], back[field]) << name << "." << field << " = " << v;
        } else {
          EXPECT_EQ(back[field], v) << name << "." << field;
        }
        ++accepted;
      } catch (const ApiError& e) {
        EXPECT_FALSE(valid) << name << ": parse refused " << field << " = " << v.dump() << " (" << e.what() << "), which its schema accepts";
        EXPECT_EQ(e.status(), 400) << name << "." << field;
        EXPECT_EQ(e.field().rfind("params." + field, 0), 0u) << name << ": the refusal of " << field << " names " << e.field();
        ++refused;
      }
    }
  }
  EXPECT_GT(accepted, 0) << name;
  EXPECT_GT(refused, 0) << name;
}

TEST(ParamTable, EveryIlcFieldParsesExactlyWhatItsSchemaAccepts) {
  check_table("learning", server::ilc_params::learning());
  check_table("detection", server::ilc_params::detection());
  check_table("q_bandwidth_search", server::ilc_params::bandwidth_search());
  check_table("wvtf", server::ilc_params::wvtf());
  check_table("ltv_q_tuning", server::ilc_params::ltv_q_tuning());
  check_table("noilc", server::ilc_params::noilc());
}

TEST(ParamTable, EveryFeedforwardFieldParsesExactlyWhatItsSchemaAccepts) {
  check_table("iv_tuning", server::ff_params::tuning(TuningMethod::kIvBasis));
  check_table("mdi_ilc", server::ff_params::tuning(TuningMethod::kMdi));
  check_table("pipeline", server::ff_params::pipeline());
  check_table("compare", server::ff_params::compare());
}

/// Every value of an enum has a name in its table that reads back as that value, and a name the
/// table lacks (another case, a near miss, empty) reads as nothing.
template <class E>
void check_names(const server::NameTable<E>& t, std::initializer_list<E> values) {
  for (E e : values) {
    const std::string n(t.name(e));
    EXPECT_FALSE(n.empty()) << "a value without a name";
    EXPECT_EQ(t.find(n), e) << n;
    std::string upper = n;
    for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    EXPECT_FALSE(t.find(upper)) << upper;
    EXPECT_FALSE(t.find(n + " ")) << n;
  }
  EXPECT_FALSE(t.find(""));
}

TEST(NameTable, EveryChoiceHasOneNameThatReadsBack) {
  namespace n = server::names;
  check_names(n::estimators(), {BasisEstimator::kInstrumentalVariable, BasisEstimator::kLeastSquares});
  EXPECT_EQ(n::estimators().find("iv"), BasisEstimator::kInstrumentalVariable);
  EXPECT_EQ(n::estimators().name(BasisEstimator::kLeastSquares), "least_squares") << "the long form is the one written";
  check_names(n::mdi_structures(), {MdiStructure::kShifted, MdiStructure::kLiteral});
  check_names(n::deltaf_selections(), {DeltaFSelection::kMinimum, DeltaFSelection::kFirstFlat});
  check_names(n::deltaf_inputs(), {DeltaFInput::kSnap, DeltaFInput::kAcceleration});
  check_names(n::unstable_candidates(), {UnstableCandidates::kExclude, UnstableCandidates::kReflectPoles});
  EXPECT_EQ(n::unstable_candidates().name(UnstableCandidates::kReflectPoles), "reflect") << "the name the API accepts is the one it writes";
  check_names(n::search_excitations(), {SearchExcitation::kReference, SearchExcitation::kStep});
  check_names(n::ilc_statuses(), {IlcStatus::kWaitingForTrial, IlcStatus::kConverged, IlcStatus::kDiverged, IlcStatus::kStopped});
  check_names(n::ilc_algorithms(), {IlcAlgorithm::kModelInversion, IlcAlgorithm::kTcInversion, IlcAlgorithm::kNoilc});
  EXPECT_EQ(n::deltaf_inputs().joined(), "snap or acceleration");
  try {
    (void)n::name_from(n::deltaf_inputs(), {{"input_kind", "jerk"}}, "input_kind", DeltaFInput::kSnap);
    ADD_FAILURE() << "jerk accepted";
  } catch (const ApiError& e) {
    EXPECT_EQ(e.field(), "params.input_kind");
    EXPECT_NE(e.detail().find("snap or acceleration"), std::string::npos) << e.detail();
  }
}

TEST(NameTable, AnUnknownStoredIlcStatusIsAnErrorNotADefault) {
  // It read back as waiting_for_trial before, so a session stored by a newer fftuned (or edited
  // by hand) took trials again.
  EXPECT_EQ(server::ilc_status_from_string("converged"), IlcStatus::kConverged);
  EXPECT_EQ(server::ilc_status_from_string("running"), IlcStatus::kWaitingForTrial);
  EXPECT_THROW(server::ilc_status_from_string("paused"), std::invalid_argument);
  EXPECT_THROW(server::ilc_status_from_string("Converged"), std::invalid_argument);
}

TEST(ParamTable, DefaultsAreTheCoreSpecs) {
  // The tables start from the core's structs: the schema says what core/ilc/procedures.h says.
  const Json p = server::ilc_params::bandwidth_search().properties();
  EXPECT_EQ(p["start_hz"]["default"], BandwidthSearchSpec{}.start_hz);
  EXPECT_EQ(p["iterations"]["default"], LearningSpec{}.iterations);
  EXPECT_EQ(p["confirm_iterations"]["default"], LearningSpec{}.confirm_iterations);
  EXPECT_EQ(p["excitation"]["default"], "reference");
  // An unbounded limit has no default in the schema (1e300 is not a number a user should see).
  EXPECT_FALSE(p["u_limit"].contains("default"));
  const Json l = server::ilc_params::ltv_q_tuning().properties();
  EXPECT_EQ(l["alpha_widths"]["default"], Json(LtvTuningSpec{}.alpha_widths));
  EXPECT_FALSE(l["lti_bandwidth_hz"].contains("default"));
}

TEST(ParamTable, ARefusalSaysWhatIsAllowed) {
  try {
    server::ilc_params::learning().parse({{"gamma", 1.5}}, "params");
    ADD_FAILURE() << "gamma 1.5 accepted";
  } catch (const ApiError& e) {
    EXPECT_EQ(e.field(), "params.gamma");
    EXPECT_NE(std::string(e.what()).find("in (0, 1]"), std::string::npos) << e.what();
  }
  try {
    server::ilc_params::bandwidth_search().parse({{"excitation", "chirp"}}, "params");
    ADD_FAILURE() << "excitation chirp accepted";
  } catch (const ApiError& e) {
    EXPECT_EQ(e.field(), "params.excitation");
    EXPECT_NE(std::string(e.what()).find("reference or step"), std::string::npos) << e.what();
  }
  try {
    server::ilc_params::ltv_q_tuning().parse({{"alpha_widths", {3, 4.5}}}, "params");
    ADD_FAILURE() << "alpha_widths 4.5 accepted";
  } catch (const ApiError& e) {
    EXPECT_EQ(e.field(), "params.alpha_widths[1]");
  }
}

}  // namespace
}  // namespace fftune::testing
