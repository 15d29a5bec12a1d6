file(GLOB_RECURSE FFTUNE_STORAGE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
if(FFTUNE_STORAGE_TESTS)
  add_executable(storage_tests ${FFTUNE_STORAGE_TESTS} backend_fixture.cc)
  # libpqxx: the PostgreSQL instances look at their database through a connection of their own.
  target_link_libraries(storage_tests PRIVATE fftune_storage GTest::gtest_main SQLite::SQLite3 PkgConfig::PQXX)
  fftune_test_target(storage_tests Eigen/Core pqxx/pqxx)
  # FFTUNE_TEST_POSTGRES (the server URL of the PostgreSQL instances) passes through from the
  # environment of ctest; without it those instances are skipped.
  fftune_add_suites(storage_tests storage)
endif()
