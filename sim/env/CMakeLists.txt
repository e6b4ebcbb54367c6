# The Env contract, observations, random numbers and batched stepping.
relnav_room(relnav_env thread_pool.cpp batched_env.cpp episode_loop.cpp)
target_link_libraries(relnav_env PUBLIC relnav_graph Threads::Threads)
