#include "web/plot/csv_cell.h"

#include <charconv>

namespace fftune::plot {
namespace {

bool is_number(std::string_view s) {
  if (s.empty()) return false;
  double v = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && end == s.data() + s.size();
}

}  // namespace

std::string csv_cell(std::string_view text) {
  std::string cell;
  const bool formula_like = !text.empty() && (text.front() == '=' || text.front() == '+' || text.front() == '-' || text.front() == '@' ||
                                              text.front() == '\t' || text.front() == '\r');
  if (formula_like && !is_number(text)) cell.push_back('\'');
  cell.append(text);
  if (cell.find_first_of(",\"\n\r") == std::string::npos) return cell;
  std::string quoted = "\"";
  for (char c : cell) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

}  // namespace fftune::plot
