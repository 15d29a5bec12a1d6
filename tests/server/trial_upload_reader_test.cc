// The trial upload reader (server/json/trial_upload_reader.h) against its oracle, the DOM route
// it replaces (parse_object, then trial_from_upload_json): on random and hostile bodies both
// give the same trial, every sample bit for bit, or the same refusal, status, field and
// message. The reader's own shortcut must also be the one taken on ordinary bodies.
#include "server/json/trial_upload_reader.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>

#include "server/http/problem.h"
#include "server/json/trial_json.h"

namespace fftune::server {
namespace {

class TrialUploadReader : public ::testing::Test {
 protected:
  TrialUploadReader() : siso_(make_preset("dai-double-mass")), mimo_(make_preset("bristow-pkm")) {
    for (auto [axis, model] : {std::pair{&siso_axis_, &siso_}, std::pair{&mimo_axis_, &mimo_}}) {
      axis->id = 1;
      axis->sample_time_s = model->sample_time_s;
      axis->inputs = model->plant.inputs();
      axis->outputs = model->plant.outputs();
    }
    small_.max_samples = 12;
    small_.max_channels = 4;
  }

  /// The route's trial as text (every sample's bits), or its refusal "status field: detail".
  /// The reference id is read from the body as trials_api.cc does, before the signals.
  template <typename Route>
  static std::string outcome(Route&& route) {
    try {
      const storage::NewTrial t = route();
      std::string out = t.source + " " + t.applied_json + " " + t.metrics_json + " N=" + std::to_string(t.length);
      for (const auto& s : t.signals) {
        const Eigen::MatrixXd& m = s.signal.samples();
        out += " " + s.name + "(" + std::to_string(m.rows()) + "x" + std::to_string(m.cols()) + "):";
        for (Eigen::Index i = 0; i < m.size(); ++i) {
          std::uint64_t bits = 0;
          std::memcpy(&bits, m.data() + i, sizeof bits);
          char hex[20];
          std::snprintf(hex, sizeof hex, "%016llx,", static_cast<unsigned long long>(bits));
          out += hex;
        }
      }
      return out;
    } catch (const ApiError& e) {
      return "refused " + std::to_string(e.status()) + " " + e.field() + ": " + e.what();
    }
  }

  std::string dom_route(const std::string& body, const TrialContext& c) const {
    return outcome([&] {
      const Json j = parse_object(body);
      (void)optional_integer(j, "reference_id", "", 1, std::int64_t{1} << 62);
      return trial_from_upload_json(j, c);
    });
  }
  std::string reader_route(const std::string& body, const TrialContext& c) const {
    return outcome([&] {
      TrialUploadBody u = read_trial_upload(body, c.limits);
      (void)optional_integer(u.body, "reference_id", "", 1, std::int64_t{1} << 62);
      return trial_from_upload(std::move(u), c);
    });
  }
  /// Whether the reader took the body itself (rather than handing it to the DOM route).
  static bool read_by_hand(const std::string& body, const InputLimits& limits) {
    try {
      return read_trial_upload(body, limits).signals.has_value();
    } catch (const ApiError&) {
      return false;
    }
  }

  TrialContext siso(const InputLimits& l) const { return {siso_axis_, siso_, nullptr, l}; }
  TrialContext mimo(const InputLimits& l) const { return {mimo_axis_, mimo_, nullptr, l}; }

  AxisModel siso_, mimo_;
  storage::AxisRecord siso_axis_, mimo_axis_;
  InputLimits limits_;
  InputLimits small_;  ///< 12 samples, 4 channels: the limit refusals within reach
};

/// Random JSON numbers in every spelling the grammar allows (and the DOM reads in its three
/// ways: int64, uint64, double).
std::string random_number(std::mt19937_64& rng) {
  std::uniform_int_distribution<int> kind(0, 13);
  std::normal_distribution<double> normal;
  char buf[64];
  switch (kind(rng)) {
    case 0: return std::to_string(static_cast<long long>(rng() >> (rng() % 64)) * (rng() % 2 ? 1 : -1));
    case 1: return std::to_string(static_cast<unsigned long long>(rng()) | (1ULL << 63));  // uint64 only
    case 2: return "123456789012345678901234567890" + std::string(rng() % 2 ? "" : "0");      // beyond 64 bits
    case 3: return rng() % 2 ? "-0" : "0";
    case 4: return rng() % 2 ? "-0.0" : "0e0";
    case 5: std::snprintf(buf, sizeof buf, "%.17g", normal(rng) * 1e-6); return buf;
    case 6: std::snprintf(buf, sizeof buf, "%.17g", std::ldexp(normal(rng), static_cast<int>(rng() % 2000) - 1000)); return buf;
    case 7: std::snprintf(buf, sizeof buf, "%.3E", normal(rng)); return buf;
    case 8: std::snprintf(buf, sizeof buf, "%de+%d", static_cast<int>(rng() % 100), static_cast<int>(rng() % 300)); return buf;
    case 9: std::snprintf(buf, sizeof buf, "%.25e", normal(rng)); return buf;  // more digits than a double holds
    case 10: return rng() % 2 ? "4.9e-324" : "2.2250738585072011e-308";     // subnormal and near it
    case 11: return rng() % 16 ? "1" : rng() % 2 ? "1e-400" : "-2.4e-324";      // rarely: underflows to zero
    case 12: return rng() % 2 ? "1.7976931348623157e308" : "-1e308";
    default: std::snprintf(buf, sizeof buf, "%.1f", normal(rng) * 1e3); return buf;
  }
}

std::string random_ws(std::mt19937_64& rng) {
  static const char* const spaces[] = {"", "", "", " ", "\n", "\t", "\r\n  "};
  return spaces[rng() % 7];
}

std::string random_array(std::mt19937_64& rng, int n) {
  std::string out = "[" + random_ws(rng);
  for (int i = 0; i < n; ++i) out += (i ? "," + random_ws(rng) : "") + random_number(rng) + random_ws(rng);
  return out + "]";
}

/// An upload body: some of the five signals, flat or per channel, with channel counts and
/// lengths that are mostly those the axis needs; optional reference_id and applied members.
std::string random_body(std::mt19937_64& rng, int channels, int max_n) {
  const char* const names[] = {"r", "y", "e", "u_ff", "u_fb"};
  const int n = 1 + static_cast<int>(rng() % static_cast<unsigned>(max_n));
  std::vector<std::string> members;
  for (const char* name : names) {
    if (std::string(name) != "e" && rng() % 3 == 0) continue;
    const int length = rng() % 20 == 0 ? n + 1 : n;
    const int chans = rng() % 20 == 0 ? channels + 1 : channels;
    std::string value;
    if (chans == 1 && rng() % 4 != 0) {
      value = random_array(rng, length);
    } else {
      value = "[" + random_ws(rng);
      for (int c = 0; c < chans; ++c) value += (c ? "," : "") + random_array(rng, length) + random_ws(rng);
      value += "]";
    }
    members.push_back("\"" + std::string(name) + "\"" + random_ws(rng) + ":" + random_ws(rng) + value);
  }
  std::shuffle(members.begin(), members.end(), rng);
  std::string signals = "{";
  for (std::size_t i = 0; i < members.size(); ++i) signals += (i ? "," : "") + random_ws(rng) + members[i];
  signals += random_ws(rng) + "}";
  std::vector<std::string> top{"\"signals\":" + random_ws(rng) + signals};
  if (rng() % 3 == 0) top.push_back("\"applied\": {\"note\": \"run \\\"7\\\" \\u00e9 {[\", \"gains\": [1, {\"k\": [2, 3]}], \"ok\": true}");
  if (rng() % 4 == 0) top.push_back("\"reference_id\": null");
  if (rng() % 5 == 0) top.push_back("\"comment\\n\": [\"]\", \"}\", \"\\\\\"]");
  std::shuffle(top.begin(), top.end(), rng);
  std::string body = random_ws(rng) + "{";
  for (std::size_t i = 0; i < top.size(); ++i) body += (i ? "," : "") + random_ws(rng) + top[i];
  return body + random_ws(rng) + "}" + random_ws(rng);
}

TEST_F(TrialUploadReader, ReadsTheHarnessBodyByHandAsTheDomRouteDoes) {
  // bench/api_driver.py's body in small: four signals, Python's shortest round-trip numbers.
  std::mt19937_64 rng(8);
  std::normal_distribution<double> noise(0.0, 1e-6);
  std::string body = "{\"signals\": {";
  for (const char* name : {"e", "y", "u_ff", "u_fb"}) {
    body += std::string(name == std::string("e") ? "" : ", ") + "\"" + name + "\": [";
    for (int k = 0; k < 2000; ++k) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%s%.17g", k ? ", " : "", noise(rng));
      body += buf;
    }
    body += "]";
  }
  body += "}}";
  EXPECT_TRUE(read_by_hand(body, limits_));
  const std::string dom = dom_route(body, siso(limits_));
  EXPECT_EQ(dom.rfind("lab ", 0), 0u) << dom.substr(0, 200);
  EXPECT_EQ(reader_route(body, siso(limits_)), dom);
}

TEST_F(TrialUploadReader, RandomBodiesGiveTheDomRoutesTrialBitForBit) {
  std::mt19937_64 rng(2026);
  int by_hand = 0, accepted = 0;
  const int bodies = 3000;
  for (int i = 0; i < bodies; ++i) {
    const bool multi = i % 3 == 0;
    const std::string body = random_body(rng, multi ? mimo_.plant.outputs() : 1, i % 2 ? 8 : 16);
    const InputLimits& limits = i % 4 == 0 ? small_ : limits_;
    const TrialContext c = multi ? mimo(limits) : siso(limits);
    const std::string dom = dom_route(body, c);
    const std::string reader = reader_route(body, c);
    // The reader refuses the first over-long signal of the body at once; the DOM route names the
    // first in its own order. Both refuse for a signal's length then, not always the same one.
    const auto length_refusal = [](const std::string& r) { return r.rfind("refused 400 signals.", 0) == 0 && r.find(" entries; the limit is ") != std::string::npos; };
    if (reader != dom && length_refusal(reader) && length_refusal(dom)) continue;
    ASSERT_EQ(reader, dom) << body;
    by_hand += read_by_hand(body, limits);
    accepted += dom.rfind("refused", 0) != 0;
  }
  // Most bodies are ordinary and must take the shortcut; the rest (underflow to zero, limits)
  // go the DOM route. Both kinds occur, and so do accepted trials and refusals.
  EXPECT_GT(by_hand, bodies / 3);
  EXPECT_LT(by_hand, bodies);
  EXPECT_GT(accepted, bodies / 4);
  EXPECT_LT(accepted, bodies);
}

TEST_F(TrialUploadReader, HostileBodiesGiveTheDomRoutesRefusals) {
  const std::string deep = std::string(70, '[') + std::string(70, ']');
  std::vector<std::string> bodies = {
      "", " ", "[]", "null", "{}", "{\"signals\": {}}", "{\"signals\": null}", "{\"signals\": []}", "{\"signals\": {\"e\": []}}",
      "{\"signals\": {\"e\": [1, 2]}", "{\"signals\": {\"e\": [1, 2]}}}", "{\"signals\": {\"e\": [1, 2]}} x", "{\"signals\": {\"e\": [1, 2,]}}",
      "{\"signals\": {\"e\": [1 2]}}", "{\"signals\" {\"e\": [1]}}", "{\"signals\": {\"e\" [1]}}", "{signals: {\"e\": [1]}}",
      "{\"signals\": {\"e\": [NaN]}}", "{\"signals\": {\"e\": [Infinity]}}", "{\"signals\": {\"e\": [-Infinity]}}", "{\"signals\": {\"e\": [inf]}}",
      "{\"signals\": {\"e\": [nan]}}", "{\"signals\": {\"e\": [1e400]}}", "{\"signals\": {\"e\": [-1e400]}}", "{\"signals\": {\"e\": [1.8e308]}}",
      "{\"signals\": {\"e\": [01]}}", "{\"signals\": {\"e\": [1.]}}", "{\"signals\": {\"e\": [.5]}}", "{\"signals\": {\"e\": [+1]}}",
      "{\"signals\": {\"e\": [-]}}", "{\"signals\": {\"e\": [1e]}}", "{\"signals\": {\"e\": [1e+]}}", "{\"signals\": {\"e\": [0x10]}}",
      "{\"signals\": {\"e\": [1, \"2\"]}}", "{\"signals\": {\"e\": [1, null]}}", "{\"signals\": {\"e\": [true]}}", "{\"signals\": {\"e\": [1, [2]]}}",
      "{\"signals\": {\"e\": [[1], 2]}}", "{\"signals\": {\"e\": [[1, 2], [3]]}}", "{\"signals\": {\"e\": [[]]}}", "{\"signals\": {\"e\": [[1], {}]}}",
      "{\"signals\": {\"e\": {\"0\": 1}}}", "{\"signals\": {\"e\": 1}}", "{\"signals\": {\"e\": \"1,2\"}}", "{\"signals\": {\"x\": [1]}}",
      "{\"signals\": {\"E\": [1]}}", "{\"signals\": {\"e\": [1], \"e\": [2, 3]}}", "{\"signals\": {\"e\": [1], \"y\": [2, 3]}}",
      "{\"signals\": {\"e\": [1]}, \"signals\": {\"e\": [2]}}", "{\"signals\": {\"e\": [1]}, \"signals\": null}",
      "{\"sig\\u006eals\": {\"e\": [1]}, \"signals\": {\"e\": [2]}}", "{\"signals\": {\"e\": [2]}, \"sig\\u006eals\": {\"e\": [1]}}",
      "{\"signals\": {\"\\u0065\": [1]}}", "{\"signals\": {\"e\": [1]}, \"applied\": null}", "{\"signals\": {\"e\": [1]}, \"applied\": [1]}",
      "{\"signals\": {\"e\": [1]}, \"applied\": {\"a\": " + deep + "}}", "{\"signals\": {\"e\": [1]}, \"applied\": {\"a\": \"\xff\"}}",
      "{\"signals\": {\"e\": [1]}, \"applied\": {\"a\": \"\\x\"}}", "{\"signals\": {\"e\": [1]}, \"applied\": {\"a\": \"\\u12\"}}",
      "{\"signals\": {\"e\": [1]}, \"applied\": {\"a\": \"tab\there\"}}", "{\"signals\": {\"e\": [1]}, \"applied\": {\"a\": \"open}",
      "{\"a\": \"\\\\\", \"signals\": {\"e\": [1]}}", "{\"a\": \"\\\", \"signals\": {\"e\": [1]}, \"b\": \"\"}",
      "{\"signals\": {\"e\": [1]}, \"reference_id\": 0}", "{\"signals\": {\"e\": [1]}, \"reference_id\": \"7\"}",
      "{\"signals\": {\"e\": [1]}, \"reference_id\": 1.5}", "\xEF\xBB\xBF{\"signals\": {\"e\": [1]}}",
      "{\"signals\": {\"e\": [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13]}}", "{\"signals\": {\"e\": [[1], [1], [1], [1], [1]]}}",
      "{\"signals\": {\"e\": [[1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13]]}}", "{\"signals\": {\"e\": [1], \"r\": [1e308], \"y\": [-1e308]}}",
      "{\"signals\": {\"e\": [1e308, 1e308], \"y\": [1e308, 0]}}", "{\"signals\": {\"e\": [1.5e308, 1.5e308]}}",
      "{\"signals\": {\"e\": " + deep + "}}", "{\"signals\": {\"e\": [1]}, \"signals\": {\"e\": [2]}, \"applied\": {}}",
      "{\"signals\": {\"e\": [-0, 0, -0.0, 0.0, -0e0]}, \"reference_id\": null}",
  };
  bodies.push_back(std::string("{\"signals\": {\"e\": [1, 2]}}\0", 27));  // a NUL after the object
  for (const std::string& body : bodies) {
    for (const InputLimits* limits : {&limits_, &small_}) {
      EXPECT_EQ(reader_route(body, siso(*limits)), dom_route(body, siso(*limits))) << body;
      EXPECT_EQ(reader_route(body, mimo(*limits)), dom_route(body, mimo(*limits))) << body;
    }
  }
  // Every cut and every single-byte change of an ordinary body, too.
  std::mt19937_64 rng(64);
  const std::string base = "{\"reference_id\": null, \"signals\": {\"e\": [1.5, -2e-3, 0, 7], \"y\": [[1, 2, 3, 4]]}, \"applied\": {\"k\": \"v\"}}";
  const char replacements[] = {'"', '[', ']', '{', '}', ',', ':', '-', '.', 'e', '0', '9', ' ', '\\', 'x', '\x01', '\xc3'};
  for (std::size_t cut = 0; cut <= base.size(); ++cut) {
    const std::string body = base.substr(0, cut);
    EXPECT_EQ(reader_route(body, siso(limits_)), dom_route(body, siso(limits_))) << body;
  }
  for (std::size_t at = 0; at < base.size(); ++at) {
    for (const char r : replacements) {
      std::string changed = base, inserted = base, removed = base;
      changed[at] = r;
      inserted.insert(at, 1, r);
      removed.erase(at, 1);
      for (const std::string& body : {changed, inserted, removed}) {
        EXPECT_EQ(reader_route(body, siso(limits_)), dom_route(body, siso(limits_))) << body;
      }
    }
  }
}

TEST_F(TrialUploadReader, NegativeZeroIntegerIsReadAsPlusZeroAsTheDomReadsIt) {
  // nlohmann reads "-0" as the integer 0 (+0.0 as a double) but "-0.0" as the double −0.0;
  // from_chars gives −0.0 for both, so the reader must undo it for integer tokens.
  const std::string body = "{\"signals\": {\"e\": [-0, -0.0, 0, -0e0]}}";
  ASSERT_TRUE(read_by_hand(body, limits_));
  const Eigen::MatrixXd e = read_trial_upload(body, limits_).signals->at("e");
  EXPECT_FALSE(std::signbit(e(0, 0)));
  EXPECT_TRUE(std::signbit(e(1, 0)));
  EXPECT_FALSE(std::signbit(e(2, 0)));
  EXPECT_TRUE(std::signbit(e(3, 0)));
  EXPECT_EQ(reader_route(body, siso(limits_)), dom_route(body, siso(limits_)));
}

TEST_F(TrialUploadReader, NumbersThatUnderflowToZeroGoTheDomRouteWhichAcceptsThem) {
  // strtod reads 1e-400 as 0 and nlohmann stores that; from_chars reports it out of range.
  const std::string body = "{\"signals\": {\"e\": [1e-400, 1], \"y\": [0, 0]}}";
  EXPECT_FALSE(read_by_hand(body, limits_));
  const std::string dom = dom_route(body, siso(limits_));
  EXPECT_EQ(dom.rfind("lab ", 0), 0u) << dom;
  EXPECT_EQ(reader_route(body, siso(limits_)), dom);
}

}  // namespace
}  // namespace fftune::server
