# What every layer uses and nothing task-specific: atomic files, the strict
# JSON reader, environment variables, local ports, the bounds settings share,
# the thread pool and the RNG. No third-party engine beyond nlohmann-json.
relnav_room(relnav_base file_io.cpp folder_lock.cpp json_strict.cpp printable.cpp system_memory.cpp thread_pool.cpp)
target_link_libraries(relnav_base PUBLIC Threads::Threads nlohmann_json::nlohmann_json)
