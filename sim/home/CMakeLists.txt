# Homes of several rooms: floor plans for the exploratory search task.
relnav_room(relnav_home home_layout.cpp)
target_link_libraries(relnav_home PUBLIC relnav_graph relnav_base)
