# Browser tests: report pages in Debian's headless Chromium through playwright-core.
# fftune.sh installs chromium and runs `npm ci` here; without node_modules the test is skipped.
find_program(NODE_EXECUTABLE node)
if(NODE_EXECUTABLE AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/node_modules/playwright-core)
  add_test(NAME browser.reports
           COMMAND ${NODE_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/reports_test.mjs
                   --fftuned $<TARGET_FILE:fftuned> --artifacts ${PROJECT_BINARY_DIR}/test-artifacts/browser)
  set_tests_properties(browser.reports PROPERTIES LABELS browser TIMEOUT 300)
else()
  message(STATUS "browser tests skipped: node or tests/browser/node_modules missing (./fftune.sh test installs them)")
endif()
