# kinds/: a job kind's own tests, one file per kind (docs/architecture.md), on the fixture of
# kinds/ff_kinds_fixture.h.
file(GLOB FFTUNE_API_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc ${CMAKE_CURRENT_SOURCE_DIR}/kinds/*_test.cc)
# plant_family.cc: the generated loops of issue 18 (a badly scaled loop for the export test).
add_executable(api_tests ${FFTUNE_API_TESTS} daemon_fixture.cc kinds/ff_kinds_fixture.cc json_schema_check.cc raw_http.cc test_postgres.cc
               ${PROJECT_SOURCE_DIR}/tests/core/plant_family/plant_family.cc)
target_link_libraries(api_tests PRIVATE fftune_server GTest::gtest_main SQLite::SQLite3 ${OpenCV_LIBS})
# FFTUNE_SOURCE_DIR: the checkout, for the fuzz regressions and bench/ scripts the tests read
# (not __FILE__, which a compiler cache may make relative).
target_compile_definitions(api_tests PRIVATE FFTUNED_BINARY="$<TARGET_FILE:fftuned>" FFTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(api_tests fftuned)
fftune_test_target(api_tests Eigen/Dense nlohmann/json.hpp httplib.h)
fftune_add_suites(api_tests api)
