#pragma once
/// @file
/// The one table of names of an enum's values: what the JSON mapping writes and reads, what a
/// schema's "enum" lists, what a stored text column holds. A name it does not have is an error
/// to its reader (find() is empty), never a default.
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace fftune::server {

template <class E>
class NameTable {
 public:
  NameTable(std::initializer_list<std::pair<E, std::string_view>> entries) : entries_(entries) {}

  /// The name of `value`; "" for a value the table lacks (a programming error its test catches).
  std::string_view name(E value) const {
    for (const auto& [e, n] : entries_)
      if (e == value) return n;
    return {};
  }

  /// The value named `name` (exact, case-sensitive); empty for another name.
  std::optional<E> find(std::string_view name) const {
    for (const auto& [e, n] : entries_)
      if (n == name) return e;
    return std::nullopt;
  }

  /// Every name, in the table's order (a schema's "enum").
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const auto& entry : entries_) out.emplace_back(entry.second);
    return out;
  }

  /// "a, b or c": for an error message.
  std::string joined() const {
    std::string out;
    for (std::size_t i = 0; i < entries_.size(); ++i) {
      if (i) out += i + 1 == entries_.size() ? " or " : ", ";
      out += entries_[i].second;
    }
    return out;
  }

 private:
  std::vector<std::pair<E, std::string_view>> entries_;
};

}  // namespace fftune::server
