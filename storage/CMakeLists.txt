# storage: the repository interface and its backends. Depends on core (signals) only.
file(GLOB_RECURSE FFTUNE_STORAGE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(fftune_storage STATIC ${FFTUNE_STORAGE_SOURCES})
target_link_libraries(fftune_storage PUBLIC fftune_core PRIVATE SQLite::SQLite3)
fftune_set_warnings(fftune_storage)
