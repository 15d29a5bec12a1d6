#include "storage/postgresql/pg_url.h"

#include <regex>

namespace fftune::storage::postgresql {

std::string redact_url(const std::string& url) {
  static const std::regex kUserPassword(R"(^([A-Za-z][A-Za-z0-9+.-]*://[^:/@?]*):[^@/?]*@)");
  static const std::regex kPasswordParameter(R"(([?&]password=)[^&]*)");
  std::string redacted = std::regex_replace(url, kUserPassword, "$1:***@");
  return std::regex_replace(redacted, kPasswordParameter, "$1***");
}

std::string with_default_parameter(const std::string& url, const std::string& name, const std::string& value) {
  const std::size_t query = url.find('?');
  if (query != std::string::npos) {
    const std::string parameters = "&" + url.substr(query + 1);
    if (parameters.find("&" + name + "=") != std::string::npos) return url;
    return url + "&" + name + "=" + value;
  }
  return url + "?" + name + "=" + value;
}

}  // namespace fftune::storage::postgresql
