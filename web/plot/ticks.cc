#include "web/plot/ticks.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include "core/common/error.h"

namespace fftune::plot {
namespace {

// Relative slack for "is k·step inside [lo, hi]" so that 0.3 is inside [0, 0.1·3].
constexpr double kSlack = 1e-9;

std::string number_text(double v) {
  std::array<char, 32> buf{};
  std::snprintf(buf.data(), buf.size(), "%.6g", v);
  return buf.data();
}

void check_limits(double lo, double hi) {
  FFTUNE_CHECK_ARG(std::isfinite(lo) && std::isfinite(hi) && lo < hi, "limits",
                   "need finite lo < hi, got [" + number_text(lo) + ", " + number_text(hi) + "]");
  FFTUNE_CHECK_ARG(std::isfinite(hi - lo) && hi - lo > 1e-12 * std::max(std::abs(lo), std::abs(hi)), "limits",
                   "span of [" + number_text(lo) + ", " + number_text(hi) + "] is not resolvable in double precision");
}

double pow10(int e) { return std::pow(10.0, e); }

long first_index(double lo, double step) { return std::lround(std::ceil(lo / step - kSlack)); }
long last_index(double hi, double step) { return std::lround(std::floor(hi / step + kSlack)); }
long tick_count(double lo, double hi, double step) { return last_index(hi, step) - first_index(lo, step) + 1; }

// Candidate major steps in ascending order, from about span/1000 up to beyond the span.
std::vector<double> candidate_steps(double span, TickRule rule) {
  std::vector<double> steps;
  if (rule == TickRule::degrees && span >= 90.0) {
    for (double s = 45.0; s < 4.0 * span; s *= 2.0) steps.push_back(s);
    return steps;
  }
  if (rule == TickRule::decibels && span >= 30.0) {
    for (int e = 1; pow10(e) < 4.0 * span; ++e)
      for (double m : {1.0, 2.0, 4.0, 5.0}) steps.push_back(m * pow10(e));
    return steps;
  }
  const int e0 = static_cast<int>(std::floor(std::log10(span))) - 3;
  for (int e = e0; e <= e0 + 5; ++e)
    for (double m : {1.0, 2.0, 5.0}) steps.push_back(m * pow10(e));
  if (rule == TickRule::integer) {  // counts (iterations, tasks): no fractional steps
    std::erase_if(steps, [](double s) { return s < 1.0 - 1e-12; });
    if (steps.empty() || steps.front() > 1.0 + 1e-12) steps.insert(steps.begin(), 1.0);
  }
  if (rule == TickRule::degrees) {  // small phase spans: 15° and 30° read better than 20° and 50°
    std::erase_if(steps, [](double s) { return s >= 10.0; });
    for (double s : {10.0, 15.0, 30.0, 45.0, 90.0}) steps.push_back(s);
  }
  return steps;
}

// Smallest number of decimals that shows every multiple of step exactly (0.05 → 2, 20 → 0).
int decimals_for(double step) {
  for (int d = 0; d < 6; ++d) {
    const double x = step * pow10(d);
    const double r = std::round(x);
    if (r >= 1.0 && std::abs(x - r) <= 1e-6 * x) return d;
  }
  return 6;
}

// Plain label of m·10^e on a log axis: as many decimals as that value needs.
std::string plain_log_label(double value, int exponent) { return format_fixed(value, std::max(0, -exponent)); }

// Grids to round auto limits to, coarsest first (each a divisor of the step, so ticks stay aligned).
std::vector<double> rounding_grids(double step, TickRule rule) {
  if (rule == TickRule::degrees && step >= 45.0) {
    std::vector<double> g;
    for (double d : {step, 45.0, 15.0, 5.0})
      if (d <= step && (g.empty() || d < g.back())) g.push_back(d);
    return g;
  }
  const double m = std::round(step / pow10(static_cast<int>(std::floor(std::log10(step) + 1e-12))));
  return {step / 2.0, (m == 2.0 || m == 4.0) ? step / 4.0 : step / 5.0, step / 10.0};
}

bool inside(double v, double lo, double hi) { return v >= lo * (1.0 - kSlack) && v <= hi * (1.0 + kSlack); }

long floor_mod(long a, long b) { return ((a % b) + b) % b; }

}  // namespace

double nice_step(double lo, double hi, int max_ticks, TickRule rule) {
  check_limits(lo, hi);
  max_ticks = std::max(max_ticks, 2);
  const std::vector<double> steps = candidate_steps(hi - lo, rule);
  // The smallest step with at most max_ticks ticks — unless that leaves fewer than two inside
  // (a ±41 axis at step 50 shows only 0): then the largest step that gives two, even if it gives
  // a tick or two more than asked (ascending candidates: the one before).
  for (std::size_t i = 0; i < steps.size(); ++i) {
    if (tick_count(lo, hi, steps[i]) > max_ticks) continue;
    if (tick_count(lo, hi, steps[i]) < 2 && i > 0 && tick_count(lo, hi, steps[i - 1]) >= 2) return steps[i - 1];
    return steps[i];
  }
  return steps.back();
}

TickSet linear_ticks(double lo, double hi, int max_ticks, TickRule rule) {
  return linear_ticks_for_step(lo, hi, nice_step(lo, hi, max_ticks, rule), rule);
}

TickSet linear_ticks_for_step(double lo, double hi, double step, TickRule rule) {
  check_limits(lo, hi);
  FFTUNE_CHECK_ARG(std::isfinite(step) && step > 0.0 && (hi - lo) / step < 1e4, "step",
                   "need a positive step of at most 10000 ticks, got " + number_text(step));
  const long k0 = first_index(lo, step);
  const long k1 = last_index(hi, step);
  TickSet ticks;
  ticks.step = step;
  const double largest = std::max(std::abs(static_cast<double>(k0) * step), std::abs(static_cast<double>(k1) * step));
  int decimals = decimals_for(step);
  double factor = 1.0;
  if (rule != TickRule::degrees && rule != TickRule::decibels && largest > 0.0 &&
      (largest >= 1e5 || decimals > 3)) {
    const int e3 = 3 * static_cast<int>(std::floor(std::log10(largest) / 3.0));
    if (e3 != 0) {
      factor = pow10(e3);
      decimals = decimals_for(step / factor);
      ticks.multiplier = "×" + power_of_ten_label(e3);
    }
  }
  for (long k = k0; k <= k1; ++k) {
    const double v = static_cast<double>(k) * step;  // k·step, not accumulated: no 0.30000000004
    ticks.major.push_back({v, format_fixed(v / factor, decimals)});
  }
  return ticks;
}

TickSet log_ticks(double lo, double hi, int max_ticks) {
  FFTUNE_CHECK_ARG(std::isfinite(lo) && std::isfinite(hi) && lo > 0.0 && lo < hi, "limits",
                   "need finite 0 < lo < hi on a log axis, got [" + number_text(lo) + ", " + number_text(hi) + "]");
  max_ticks = std::max(max_ticks, 2);
  const double l0 = std::log10(lo);
  const double l1 = std::log10(hi);
  const int e_lo = static_cast<int>(std::ceil(l0 - kSlack));
  const int e_hi = static_cast<int>(std::floor(l1 + kSlack));
  const int e_first = static_cast<int>(std::floor(l0 + kSlack));  // decade holding lo
  TickSet ticks;

  if (e_hi - e_lo + 1 >= 2) {  // at least two decades inside: decade majors
    int stride = 1;
    for (int s : {1, 2, 3, 5, 10, 20, 50, 100}) {
      stride = s;
      long n = 0;
      for (int e = e_lo; e <= e_hi; ++e) n += floor_mod(e, s) == 0 ? 1 : 0;
      if (n <= max_ticks) break;
    }
    const bool plain = e_lo >= -2 && e_hi <= 3;
    for (int e = e_lo; e <= e_hi; ++e) {
      if (floor_mod(e, stride) != 0) {
        ticks.minor.push_back(pow10(e));
        continue;
      }
      ticks.major.push_back({pow10(e), plain ? plain_log_label(pow10(e), e) : power_of_ten_label(e)});
    }
    if (stride == 1) {
      for (int e = e_first; e <= e_hi; ++e)
        for (int k = 2; k <= 9; ++k)
          if (const double v = k * pow10(e); inside(v, lo, hi)) ticks.minor.push_back(v);
    }
    std::sort(ticks.minor.begin(), ticks.minor.end());
    return ticks;
  }

  // Less than two decades: 1-2-5 majors, or every k·10ⁿ if that gives fewer than two.
  auto majors_from = [&](std::initializer_list<int> mantissas) {
    std::vector<Tick> out;
    for (int e = e_first; e <= e_hi + 1; ++e)
      for (int m : mantissas)
        if (const double v = m * pow10(e); inside(v, lo, hi)) out.push_back({v, plain_log_label(v, e)});
    return out;
  };
  ticks.major = majors_from({1, 2, 5});
  if (ticks.major.size() < 2) ticks.major = majors_from({1, 2, 3, 4, 5, 6, 7, 8, 9});
  while (static_cast<int>(ticks.major.size()) > max_ticks) {  // thin out: keep every other tick
    std::vector<Tick> thinned;
    for (std::size_t i = 0; i < ticks.major.size(); i += 2) thinned.push_back(ticks.major[i]);
    ticks.major = std::move(thinned);
  }
  if (ticks.major.size() < 2) return linear_ticks(lo, hi, max_ticks, TickRule::plain);  // zoomed far in
  for (int e = e_first; e <= e_hi + 1; ++e)
    for (int k = 1; k <= 9; ++k) {
      const double v = k * pow10(e);
      const bool is_major = std::any_of(ticks.major.begin(), ticks.major.end(),
                                        [&](const Tick& t) { return std::abs(t.value - v) <= 1e-9 * v; });
      if (!is_major && inside(v, lo, hi)) ticks.minor.push_back(v);
    }
  return ticks;
}

Limits auto_limits(Scale scale, double data_min, double data_max, int max_ticks, TickRule rule, double pad,
                   double* step_out) {
  FFTUNE_CHECK_ARG(pad >= 0.0 && pad <= 0.5, "pad", "must be in [0, 0.5], got " + number_text(pad));
  if (step_out != nullptr) *step_out = 0.0;
  FFTUNE_CHECK_ARG(std::isfinite(data_min) && std::isfinite(data_max) && data_min <= data_max, "data",
                   "need a finite range min <= max, got [" + number_text(data_min) + ", " + number_text(data_max) + "]");
  if (scale == Scale::log10) {
    FFTUNE_CHECK_ARG(data_min > 0.0, "data", "a log axis needs positive data, got min " + number_text(data_min));
    double lo = data_min;
    double hi = data_max;
    if (hi / lo < 1.0 + 1e-12) {
      lo /= 3.0;
      hi *= 3.0;
    }
    if (pad > 0.0) {
      const double widen = std::pow(10.0, pad * std::max(1.0, std::log10(hi / lo)));
      lo /= widen;
      hi *= widen;
    }
    auto snap = [pad](double v, bool up) {
      const int e = static_cast<int>(std::floor(std::log10(v)));
      const double m = v / pow10(e);  // in [1, 10)
      static constexpr std::array<double, 4> k125{1.0, 2.0, 5.0, 10.0};
      if (pad > 0.0) {
        if (up) return *std::find_if(k125.begin(), k125.end(), [&](double k) { return k >= m * (1.0 - kSlack); }) * pow10(e);
        return *std::find_if(k125.rbegin(), k125.rend(), [&](double k) { return k <= m * (1.0 + kSlack); }) * pow10(e);
      }
      return (up ? std::ceil(m - 1e-9) : std::floor(m + 1e-9)) * pow10(e);
    };
    return {snap(lo, false), snap(hi, true)};
  }
  double lo = data_min;
  double hi = data_max;
  if (hi - lo <= 1e-12 * std::max(std::abs(lo), std::abs(hi))) {  // zero width, or below double resolution
    lo = hi = 0.5 * (lo + hi);
    const double half = lo == 0.0 ? 1.0 : 0.1 * std::abs(lo);
    lo -= half;
    hi += half;
  } else if (pad > 0.0) {
    const double margin = pad * (hi - lo);
    lo -= margin;
    hi += margin;
  }
  const double step = nice_step(lo, hi, max_ticks, rule);
  if (step_out != nullptr) *step_out = step;
  const double budget = 0.05 * (hi - lo);  // room rounding may add, both ends together
  Limits rounded{lo, hi};
  for (double grid : rounding_grids(step, rule)) {
    rounded = {std::floor(lo / grid + kSlack) * grid, std::ceil(hi / grid - kSlack) * grid};
    if ((lo - rounded.min) + (rounded.max - hi) <= budget) break;
  }
  return rounded;
}

TickRule resolve_tick_rule(TickRule rule, std::string_view axis_label) {
  if (rule != TickRule::automatic) return rule;
  const auto open = axis_label.rfind('(');
  const auto close = axis_label.rfind(')');
  if (open == std::string_view::npos || close == std::string_view::npos || close < open) return TickRule::plain;
  const std::string_view unit = axis_label.substr(open + 1, close - open - 1);
  if (unit == "°" || unit == "deg" || unit == "degrees") return TickRule::degrees;
  if (unit == "dB") return TickRule::decibels;
  return TickRule::plain;
}

std::string format_fixed(double value, int decimals) {
  std::array<char, 64> buf{};
  std::snprintf(buf.data(), buf.size(), "%.*f", std::clamp(decimals, 0, 12), value);
  std::string s = buf.data();
  if (s.front() != '-') return s;
  if (s.find_first_not_of("-0.") == std::string::npos) return s.substr(1);  // "-0.00" → "0.00"
  return "\u2212" + s.substr(1);
}

std::string power_of_ten_label(int exponent) {
  static constexpr std::array<const char*, 10> digits{"\u2070", "\u00B9", "\u00B2", "\u00B3", "\u2074",
                                                      "\u2075", "\u2076", "\u2077", "\u2078", "\u2079"};
  std::string s = "10";
  if (exponent < 0) s += "\u207B";
  const std::string decimal = std::to_string(std::abs(exponent));
  for (char c : decimal) s += digits[static_cast<std::size_t>(c - '0')];
  return s;
}

std::string label_with_multiplier(const std::string& label, const std::string& multiplier) {
  if (multiplier.empty()) return label;
  if (label.empty()) return multiplier;
  const auto open = label.rfind('(');
  if (!label.empty() && label.back() == ')' && open != std::string::npos)
    return label.substr(0, open + 1) + multiplier + " " + label.substr(open + 1);
  return label + " (" + multiplier + ")";
}

}  // namespace fftune::plot
