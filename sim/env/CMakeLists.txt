# The Env contract, observations, random numbers, batched stepping, and the
# strict JSON reader every user-facing file goes through.
relnav_room(relnav_env thread_pool.cpp batched_env.cpp episode_loop.cpp json_strict.cpp)
target_link_libraries(relnav_env PUBLIC relnav_graph Threads::Threads nlohmann_json::nlohmann_json)
