# core: numerics and tuning procedures. No I/O, no JSON, no threads; Eigen only.
file(GLOB_RECURSE FFTUNE_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(fftune_core STATIC ${FFTUNE_CORE_SOURCES})
target_include_directories(fftune_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(fftune_core PUBLIC Eigen3::Eigen)
fftune_set_warnings(fftune_core)
fftune_precompile(fftune_core Eigen/Dense vector string cmath algorithm optional stdexcept)
