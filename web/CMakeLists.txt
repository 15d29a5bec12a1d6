# web: off-screen plots (OpenCV → PNG), figures and HTML report pages. May use core and storage.
find_package(mstch REQUIRED)
file(GLOB_RECURSE FFTUNE_WEB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(fftune_web STATIC ${FFTUNE_WEB_SOURCES})
target_link_libraries(fftune_web PUBLIC fftune_core ${OpenCV_LIBS} PRIVATE mstch::mstch)
target_include_directories(fftune_web SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
fftune_set_warnings(fftune_web)
fftune_precompile(fftune_web Eigen/Dense opencv2/core.hpp opencv2/imgproc.hpp string vector)
