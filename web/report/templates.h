#pragma once
// The mustache templates of the report pages (private to web/report).
namespace fftune::report::templates {
extern const char* const kLayout;
extern const char* const kIndex;
extern const char* const kAxis;
extern const char* const kMessage;
extern const char* const kLogin;
extern const char* const kTrialsTable;
extern const char* const kActivitySections;
extern const char* const kDocument;
}  // namespace fftune::report::templates
