# The Env contract, observations, batched stepping, the episode engine and the
# evaluation contract every task and policy shares.
relnav_room(relnav_env batched_env.cpp episode_loop.cpp evaluation.cpp)
target_link_libraries(relnav_env PUBLIC relnav_base relnav_graph)
