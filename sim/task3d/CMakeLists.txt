# The 3D tasks: relational scene generation (the directed scene and the
# exploratory home scene, sharing the object placer), the navigate-and-choose
# env and its rules, the privileged oracle.
relnav_room(relnav_task3d placement_3d.cpp scene_3d.cpp home_scene_3d.cpp env_3d.cpp oracle_3d.cpp)
target_link_libraries(relnav_task3d PUBLIC relnav_env relnav_render relnav_nav relnav_home)
