file(GLOB_RECURSE FFTUNE_CORE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
# plant_family.cc: the generated loops of issue 18, shared with bench/plant_family_bench.cc.
add_executable(core_tests ${FFTUNE_CORE_TESTS} ${CMAKE_CURRENT_SOURCE_DIR}/plant_family/plant_family.cc)
target_link_libraries(core_tests PRIVATE fftune_core GTest::gtest_main)
target_compile_definitions(core_tests PRIVATE FFTUNE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(core_tests PRIVATE nlohmann_json::nlohmann_json)
fftune_test_target(core_tests Eigen/Dense nlohmann/json.hpp)
fftune_add_suites(core_tests core)
