#include "server/io/formats.h"

#include <algorithm>
#include <cctype>

#include "server/http/problem.h"

namespace fftune::server {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool has(const std::string& haystack, const char* needle) { return haystack.find(needle) != std::string::npos; }

}  // namespace

SignalFormat upload_format(const Request& request) {
  const std::string type = lower(request.header("content-type").value_or("application/json"));
  if (has(type, kMatMediaType)) return SignalFormat::kMat;
  if (has(type, "text/csv")) return SignalFormat::kCsv;
  if (has(type, "application/octet-stream")) {
    const auto format = request.query_value("format");
    if (format == "mat") return SignalFormat::kMat;
    if (format == "csv") return SignalFormat::kCsv;
    if (format == "json") return SignalFormat::kJson;
    throw ApiError(415, "Unsupported Media Type", "an application/octet-stream body needs ?format=mat (or csv, json)", "content-type");
  }
  if (has(type, "json")) return SignalFormat::kJson;
  throw ApiError(415, "Unsupported Media Type",
                 "send application/json, text/csv or application/x-matlab-data (or application/octet-stream with ?format=mat); got " +
                     type.substr(0, 100),
                 "content-type");
}

SignalFormat download_format(const Request& request) {
  if (const auto format = request.query_value("format")) {
    if (*format == "json" || *format == "application/json") return SignalFormat::kJson;
    if (*format == "csv" || *format == "text/csv") return SignalFormat::kCsv;
    if (*format == "mat" || *format == kMatMediaType) return SignalFormat::kMat;
    throw ApiError::bad_request("format must be json, csv or mat", "format");
  }
  const std::string accept = lower(request.header("accept").value_or(""));
  if (has(accept, kMatMediaType)) return SignalFormat::kMat;
  if (has(accept, "text/csv")) return SignalFormat::kCsv;
  return SignalFormat::kJson;
}

Response mat_response(std::string bytes, const std::string& filename) {
  std::string safe;
  for (char ch : filename) safe += (std::isalnum(static_cast<unsigned char>(ch)) || ch == '.' || ch == '-' || ch == '_') ? ch : '_';
  Response r = Response::text(200, kMatMediaType, std::move(bytes));
  r.headers["Content-Disposition"] = "attachment; filename=\"" + safe + "\"";
  return r;
}

}  // namespace fftune::server
