#pragma once
/// @file
/// The time and size budget of one HTTP request on a connection: how long its request line and
/// headers may take, how slowly its body may arrive and how large its headers may be
/// (docs/reliability.md "Slow clients"). Transport-neutral: the connection hands it every byte
/// as the HTTP parser consumes it and asks it how long the next read may wait.
///
/// Per-read timeouts alone do not stop a client that sends one byte a second (slowloris): each
/// byte restarts them. The budget's deadlines are totals:
///   head:  t_first_byte + header_timeout
///   body:  t_head_end + body_grace + body_bytes / min_body_rate
/// so a body that keeps arriving at min_body_rate or faster never runs out, and one that stalls
/// does so at most body_grace (plus what its bytes so far earned) after it stalled.

#include <chrono>
#include <cstddef>

namespace fftune::server {

/// The limits every request on a connection gets.
struct RequestLimits {
  std::chrono::milliseconds header_timeout{10'000};  ///< request line and headers, from their first byte
  std::chrono::milliseconds body_grace{10'000};      ///< a body's first seconds, whatever its rate
  double min_body_bytes_per_s = 64.0 * 1024.0;       ///< the body's average rate after the grace (> 0)
  std::size_t max_header_bytes = 64u << 10;          ///< request line and headers together
  std::size_t max_header_line_bytes = 8192;          ///< one header line with its CR LF (cpp-httplib's own limit)
};

/// One request's budget. Not thread-safe: one connection's thread uses it.
class RequestBudget {
 public:
  using Clock = std::chrono::steady_clock;
  enum class Phase { kHead, kBody };
  /// Why a request was cut off (kNone while it is within its budget).
  enum class Breach { kNone, kHeaderTimeout, kBodyTimeout, kRequestLineTooLong, kHeadersTooLarge, kBodyTooLarge };

  /// @throws std::invalid_argument if a timeout is negative, the rate is not > 0 or a size is 0.
  explicit RequestBudget(RequestLimits limits);

  /// A new request begins: its first byte is available at `now`. Resets everything.
  void start(Clock::time_point now);
  /// Accounts for `n` bytes the parser consumes at `now`, scanning the head for its end (the
  /// first empty line after the request line) and its sizes.
  /// @return false if they may not be consumed: the head would pass max_header_bytes
  ///         (breach() is then kRequestLineTooLong or kHeadersTooLarge) or the body its limit
  ///         (kBodyTooLarge).
  bool consume(const char* data, std::size_t n, Clock::time_point now);
  /// Limits the body (every byte after the head, chunk framing included) to `max_bytes`, for
  /// this request: consume() refuses what would pass it (breach() kBodyTooLarge). Set once the
  /// head is read and the route known (server/http/router.h BodyLimit); start() lifts it.
  void limit_body(std::size_t max_bytes) { max_body_bytes_ = max_bytes; }
  std::size_t max_body_bytes() const { return max_body_bytes_; }
  /// The latest moment the next read of this request may wait until.
  Clock::time_point deadline() const;
  /// A read gave up at deadline(): records kHeaderTimeout or kBodyTimeout by phase.
  void timed_out();

  Phase phase() const { return phase_; }
  Breach breach() const { return breach_; }
  std::size_t head_bytes() const { return head_bytes_; }
  std::size_t body_bytes() const { return body_bytes_; }
  const RequestLimits& limits() const { return limits_; }

 private:
  RequestLimits limits_;
  Phase phase_ = Phase::kHead;
  Breach breach_ = Breach::kNone;
  Clock::time_point head_start_{};
  Clock::time_point body_start_{};
  std::size_t head_bytes_ = 0;
  std::size_t body_bytes_ = 0;
  std::size_t max_body_bytes_ = static_cast<std::size_t>(-1);
  std::size_t line_index_ = 0;  // 0: the request line
  std::size_t line_bytes_ = 0;  // bytes of the current line so far
  bool line_has_cr_ = false;    // the current line's last byte was CR
};

}  // namespace fftune::server
