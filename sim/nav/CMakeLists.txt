# The floor's occupancy grid and geodesic distances.
relnav_room(relnav_nav nav_grid.cpp)
target_link_libraries(relnav_nav PUBLIC relnav_graph)
