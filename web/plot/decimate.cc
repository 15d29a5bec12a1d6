#include "web/plot/decimate.h"

#include <cmath>
#include <cstddef>

namespace fftune::plot {

void MinMaxDecimator::add(const cv::Point2d& p) {
  const double column = std::floor(p.x);
  if (count_ > 0 && column != column_) close_column();
  if (count_ == 0) {
    column_ = column;
    first_ = lowest_ = highest_ = last_ = p;
    lowest_at_ = highest_at_ = 0;
    count_ = 1;
    return;
  }
  if (p.y < lowest_.y) {
    lowest_ = p;
    lowest_at_ = count_;
  }
  if (p.y > highest_.y) {
    highest_ = p;
    highest_at_ = count_;
  }
  last_ = p;
  ++count_;
}

void MinMaxDecimator::close_column() {
  if (count_ == 0) return;
  // first, the two extremes in their original order, last — each position at most once
  const std::size_t last_at = count_ - 1;
  const bool low_first = lowest_at_ <= highest_at_;
  const std::size_t a_at = low_first ? lowest_at_ : highest_at_;
  const std::size_t b_at = low_first ? highest_at_ : lowest_at_;
  kept_.push_back(first_);
  if (a_at != 0) kept_.push_back(low_first ? lowest_ : highest_);
  if (b_at != a_at && b_at != 0) kept_.push_back(low_first ? highest_ : lowest_);
  if (last_at != b_at && last_at != a_at && last_at != 0) kept_.push_back(last_);
  count_ = 0;
}

std::vector<cv::Point2d> MinMaxDecimator::take() {
  close_column();
  std::vector<cv::Point2d> out;
  out.swap(kept_);
  return out;
}

std::vector<cv::Point2d> decimate_min_max(std::span<const cv::Point2d> pixel_points) {
  MinMaxDecimator d;
  for (const cv::Point2d& p : pixel_points) d.add(p);
  return d.take();
}

}  // namespace fftune::plot
