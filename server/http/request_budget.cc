#include "server/http/request_budget.h"

#include <stdexcept>
#include <string>

namespace fftune::server {

RequestBudget::RequestBudget(RequestLimits limits) : limits_(limits) {
  if (limits_.header_timeout.count() < 0 || limits_.body_grace.count() < 0) {
    throw std::invalid_argument("request timeouts must be ≥ 0 (header " + std::to_string(limits_.header_timeout.count()) + " ms, body grace " +
                                std::to_string(limits_.body_grace.count()) + " ms)");
  }
  if (!(limits_.min_body_bytes_per_s > 0)) {
    throw std::invalid_argument("the minimum body rate must be > 0 bytes/s, not " + std::to_string(limits_.min_body_bytes_per_s));
  }
  if (limits_.max_header_bytes == 0 || limits_.max_header_line_bytes == 0) {
    throw std::invalid_argument("header size limits must be > 0");
  }
}

void RequestBudget::start(Clock::time_point now) {
  phase_ = Phase::kHead;
  breach_ = Breach::kNone;
  head_start_ = now;
  body_start_ = now;
  head_bytes_ = body_bytes_ = 0;
  max_body_bytes_ = static_cast<std::size_t>(-1);
  line_index_ = line_bytes_ = 0;
  line_has_cr_ = false;
}

bool RequestBudget::consume(const char* data, std::size_t n, Clock::time_point now) {
  std::size_t i = 0;
  while (phase_ == Phase::kHead && i < n) {
    if (head_bytes_ + 1 > limits_.max_header_bytes) {
      breach_ = line_index_ == 0 ? Breach::kRequestLineTooLong : Breach::kHeadersTooLarge;
      return false;
    }
    const char c = data[i++];
    ++head_bytes_;
    ++line_bytes_;
    if (c != '\n') {
      line_has_cr_ = c == '\r';
      // cpp-httplib answers a header line over its limit with a plain 400; remember why.
      if (line_index_ > 0 && line_bytes_ > limits_.max_header_line_bytes && breach_ == Breach::kNone) breach_ = Breach::kHeadersTooLarge;
      continue;
    }
    // The empty line (CR LF alone, as cpp-httplib requires) after the request line ends the head.
    const bool empty_line = line_has_cr_ && line_bytes_ == 2;
    if (line_index_ > 0 && empty_line) {
      phase_ = Phase::kBody;
      body_start_ = now;
    }
    ++line_index_;
    line_bytes_ = 0;
    line_has_cr_ = false;
  }
  if (phase_ == Phase::kBody) {
    if (body_bytes_ > max_body_bytes_ || n - i > max_body_bytes_ - body_bytes_) {
      breach_ = Breach::kBodyTooLarge;
      return false;
    }
    body_bytes_ += n - i;
  }
  return true;
}

RequestBudget::Clock::time_point RequestBudget::deadline() const {
  if (phase_ == Phase::kHead) return head_start_ + limits_.header_timeout;
  const std::chrono::duration<double> earned(static_cast<double>(body_bytes_) / limits_.min_body_bytes_per_s);
  return body_start_ + limits_.body_grace + std::chrono::duration_cast<Clock::duration>(earned);
}

void RequestBudget::timed_out() {
  breach_ = phase_ == Phase::kHead ? Breach::kHeaderTimeout : Breach::kBodyTimeout;
}

}  // namespace fftune::server
