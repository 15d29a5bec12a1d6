add_subdirectory(core)
add_subdirectory(storage)
add_subdirectory(web)
add_subdirectory(server)
