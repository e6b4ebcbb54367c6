# What every layer uses and nothing task-specific: atomic files, the strict
# JSON reader, environment variables, local ports, the bounds settings share,
# the thread pool, the RNG and what made a result (provenance.h). No
# third-party engine beyond nlohmann-json.
relnav_room(relnav_base file_io.cpp folder_lock.cpp json_strict.cpp printable.cpp provenance.cpp system_memory.cpp
  thread_pool.cpp)
target_link_libraries(relnav_base PUBLIC Threads::Threads nlohmann_json::nlohmann_json)
# The source's commit, looked up at every build (rewritten only when it changes).
set(version_header ${PROJECT_BINARY_DIR}/generated/relnav_version.h)
add_custom_target(relnav_version
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${version_header} -P ${PROJECT_SOURCE_DIR}/cmake/relnav_version.cmake
  BYPRODUCTS ${version_header}
  COMMENT "relnav commit")
add_dependencies(relnav_base relnav_version)
target_include_directories(relnav_base PRIVATE ${PROJECT_BINARY_DIR}/generated)
