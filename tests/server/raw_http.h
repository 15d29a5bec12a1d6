#pragma once
// HTTP over a plain socket, byte for byte as the test writes it: for requests a well-behaved
// client library would never send (non-canonical paths, duplicate or malformed framing headers,
// slow or stalled clients).
#include <map>
#include <string>

namespace fftune::testing {

/// A TCP connection to 127.0.0.1:port from `source` (any 127.0.0.0/8 address is the loopback
/// interface on Linux, so several "hosts" can be simulated). −1 on failure.
int connect_from(int port, const std::string& source = "127.0.0.1");

/// Sends all of `data`; false if the connection broke.
bool send_all(int fd, const std::string& data);

/// Reads what the daemon sends until it closes the connection or `timeout_s` passes.
/// @return the bytes received and whether the daemon closed the connection.
std::pair<std::string, bool> read_until_closed(int fd, double timeout_s);

/// One answer as read off the wire.
struct RawResponse {
  int status = 0;                              ///< 0: no status line arrived
  std::multimap<std::string, std::string> headers;  ///< names lower-case
  std::string body;                            ///< everything after the head
  bool closed = false;                         ///< the daemon closed the connection within the timeout
  std::string raw;                             ///< all bytes received
};

/// Parses the first response in `bytes` (status line, headers, rest as body).
RawResponse parse_raw_response(const std::string& bytes);

/// Connects, sends `request` exactly, reads until the daemon closes (or `timeout_s`), parses the
/// first answer. Send "Connection: close" for a request the daemon would otherwise keep alive.
RawResponse raw_exchange(int port, const std::string& request, double timeout_s = 10.0);

}  // namespace fftune::testing
