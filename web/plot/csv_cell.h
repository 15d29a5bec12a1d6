#pragma once
/// @file
/// One cell of the CSV downloads (figures, report lists, comparisons): RFC 4180 quoting, and
/// OWASP's rule against formula injection ("CSV Injection"): a text cell whose first character a
/// spreadsheet takes for a formula (= + - @, TAB, CR) gets a leading single quote, so that a name
/// such as =HYPERLINK(…) is shown, not run. A cell that is a number is left as it is (-1.5 is
/// data, not a formula).

#include <string>
#include <string_view>

namespace fftune::plot {

/// `text` as one CSV cell (see the file comment).
std::string csv_cell(std::string_view text);

}  // namespace fftune::plot
