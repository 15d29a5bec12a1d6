add_subdirectory(core)
add_subdirectory(storage)
add_subdirectory(web)
add_subdirectory(server)
add_subdirectory(browser)
# Debian's python3 (not a virtual environment's): the client and docs tests run with it.
find_program(FFTUNE_SYSTEM_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
add_subdirectory(clients)
add_subdirectory(docs)
