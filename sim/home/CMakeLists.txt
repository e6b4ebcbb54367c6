# Homes of several rooms for the exploratory search task: floor plans, and
# their walls and typed rooms as the start of a 3D world.
relnav_room(relnav_home home_layout.cpp home_world.cpp)
target_link_libraries(relnav_home PUBLIC relnav_graph relnav_base relnav_physics)
