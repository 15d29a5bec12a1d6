# storage: the repository interface and its backends (SQLite, PostgreSQL). Depends on core (signals)
# only; the database client libraries are private to it.
find_package(PkgConfig REQUIRED)
# libpqxx 6 (Debian: libpqxx-dev) and, through it, libpq. GLOBAL: the storage tests use it too.
pkg_check_modules(PQXX REQUIRED IMPORTED_TARGET GLOBAL libpqxx)

file(GLOB_RECURSE FFTUNE_STORAGE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(fftune_storage STATIC ${FFTUNE_STORAGE_SOURCES})
target_link_libraries(fftune_storage PUBLIC fftune_core PRIVATE SQLite::SQLite3 PkgConfig::PQXX)
fftune_set_warnings(fftune_storage)
fftune_precompile(fftune_storage Eigen/Core pqxx/pqxx string vector optional chrono)
