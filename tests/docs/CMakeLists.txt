# docs/api.md as a test: every shell block runs, in order, in one bash against a fresh fftuned,
# and each answer the doc shows is compared with the daemon's (tests/docs/api_curl_test.py; the
# convention is at the top of both). Debian's python3 (standard library only), bash, curl and jq
# (fftune.sh PACKAGES); without one of them the test reports itself skipped.
if(FFTUNE_SYSTEM_PYTHON3)
  add_test(NAME docs.api_curl
           COMMAND ${FFTUNE_SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/api_curl_test.py ${PROJECT_SOURCE_DIR}/docs/api.md)
  set_tests_properties(docs.api_curl PROPERTIES LABELS docs TIMEOUT 300 SKIP_RETURN_CODE 77
                       ENVIRONMENT "FFTUNED=$<TARGET_FILE:fftuned>")
else()
  message(STATUS "docs test skipped: /usr/bin/python3 missing (./fftune.sh test installs it)")
endif()
