#pragma once
/// @file
/// Which data format a request sends or wants, for the endpoints that take and give signals as
/// JSON, CSV or MATLAB .mat (docs/api.md "MATLAB .mat files").

#include <string>

#include "server/http/request.h"

namespace fftune::server {

enum class SignalFormat { kJson, kCsv, kMat };

/// The media type of a .mat file (no registered one exists; this is the one MATLAB users meet).
inline constexpr const char* kMatMediaType = "application/x-matlab-data";

/// The format of an upload's body: Content-Type application/json, text/csv or
/// application/x-matlab-data; application/octet-stream with ?format=json|csv|mat. No
/// Content-Type is JSON. @throws ApiError 415 (field "content-type") for anything else.
SignalFormat upload_format(const Request& request);

/// The format a download should have: ?format=json|csv|mat (or the media type itself), else the
/// Accept header (text/csv, application/x-matlab-data), else JSON.
/// @throws ApiError 400 (field "format") for another ?format=.
SignalFormat download_format(const Request& request);

/// A binary .mat response with a Content-Disposition file name (characters outside
/// [A-Za-z0-9._-] become '_').
Response mat_response(std::string bytes, const std::string& filename);

}  // namespace fftune::server
