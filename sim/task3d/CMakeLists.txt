# The 3D task: relational scene generation, the navigate-and-choose env and its
# rules, the privileged oracle.
relnav_room(relnav_task3d scene_3d.cpp env_3d.cpp oracle_3d.cpp)
target_link_libraries(relnav_task3d PUBLIC relnav_env relnav_render relnav_nav)
