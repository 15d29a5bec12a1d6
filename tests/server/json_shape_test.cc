// scan_json_shape (server/json/json_util.h): the DOM estimate a request body is refused by,
// against glibc's own count of the heap nlohmann's DOM takes (mallinfo2 before and after the
// parse, the DOM kept alive), for the shapes a client can send: numbers as a lab writes them,
// the cheapest text per value ("0,", "[],", "{}", short keys, short and long strings), nesting.
#include <gtest/gtest.h>
#include <malloc.h>

#include <string>

#include "server/http/problem.h"
#include "server/json/json_util.h"

namespace fftune::server {
namespace {

std::size_t heap_in_use() {
  const struct mallinfo2 m = mallinfo2();
  return m.uordblks + m.hblkhd;
}

/// The heap nlohmann's DOM of `text` takes.
std::size_t dom_bytes(const std::string& text) {
  malloc_trim(0);
  const std::size_t before = heap_in_use();
  Json j = Json::parse(text);
  const std::size_t after = heap_in_use();
  return after > before ? after - before : 0;
}

std::string repeated(const std::string& open, const std::string& item, const std::string& close, int n) {
  std::string s = open;
  for (int i = 0; i < n; ++i) s += (i ? "," : "") + item;
  return s + close;
}

std::string object_of(int n, const std::string& value, int key_length) {
  std::string s = "{";
  for (int i = 0; i < n; ++i) {
    std::string key = std::to_string(i);
    key.insert(0, static_cast<std::size_t>(std::max(0, key_length - static_cast<int>(key.size()))), 'k');
    s += (i ? "," : "") + std::string("\"") + key + "\":" + value;
  }
  return s + "}";
}

TEST(JsonShape, TheDomEstimateBoundsWhatGlibcCountsAndIsNotFarAbove) {
  const int n = 200000;
  const std::vector<std::pair<std::string, std::string>> bodies = {
      {"numbers as a lab writes them", "{\"e\":" + repeated("[", "1.234567890123e-05", "]", n) + "}"},
      {"zeros", "{\"e\":" + repeated("[", "0", "]", n) + "}"},
      {"empty arrays", "{\"a\":" + repeated("[", "[]", "]", n) + "}"},
      {"empty objects", "{\"a\":" + repeated("[", "{}", "]", n) + "}"},
      {"nested pairs", "{\"a\":" + repeated("[", "[1,[2,3]]", "]", n / 4) + "}"},
      {"short keys", object_of(n / 2, "0", 6)},
      {"long keys", object_of(n / 4, "true", 40)},
      {"short strings", "{\"s\":" + repeated("[", "\"ab\"", "]", n) + "}"},
      {"long strings", "{\"s\":" + repeated("[", "\"" + std::string(60, 'x') + "\"", "]", n / 4) + "}"},
  };
  for (const auto& [what, text] : bodies) {
    const JsonShape shape = scan_json_shape(text);
    const double estimate = static_cast<double>(shape.estimated_dom_bytes());
    const double measured = static_cast<double>(dom_bytes(text));
    ASSERT_GT(measured, 0.0) << what;
    EXPECT_GE(estimate, measured) << what << ": " << shape.values << " values; glibc counts " << measured << " bytes";
    EXPECT_LE(estimate, 3.0 * measured + 65536.0) << what << ": estimate " << estimate << ", glibc " << measured;
  }
}

TEST(JsonShape, CountsDepthAndSkipsWhatIsInsideStrings) {
  EXPECT_EQ(scan_json_shape("[[[[]]]]").max_depth, 4);
  EXPECT_EQ(scan_json_shape("{\"a\": \"[[[[\\\"]]]]\"}").max_depth, 1);
  const JsonShape s = scan_json_shape("{\"a\": [1, -2.5e3, true, null, \"x\", {\"b\": false}]}");
  EXPECT_EQ(s.members, 2u);
  EXPECT_EQ(s.strings, 1u);
  EXPECT_EQ(s.containers, 3u);
  EXPECT_EQ(s.values, 9u);  // the two objects, the array, its five other entries and b's false
}

TEST(JsonShape, ParseObjectRefusesWhatWouldNotFitBeforeParsingIt) {
  // 64 MiB of "[],": about 1.5 GB of DOM; 100 levels of nesting.
  std::string cheap = "{\"a\":[";
  cheap.reserve(64u << 20);
  while (cheap.size() < (64u << 20)) cheap += "[],";
  cheap.back() = ']';
  cheap += "}";
  try {
    parse_object(cheap);
    FAIL() << "accepted";
  } catch (const ApiError& e) {
    EXPECT_EQ(e.status(), 413);
    EXPECT_NE(e.detail().find("would take about"), std::string::npos) << e.detail();
  }
  EXPECT_THROW(parse_object(std::string(100, '[') + std::string(100, ']')), ApiError);
  EXPECT_NO_THROW(parse_object("{\"e\":" + repeated("[", "1.234567890123e-05", "]", 100000) + "}"));
}

}  // namespace
}  // namespace fftune::server
