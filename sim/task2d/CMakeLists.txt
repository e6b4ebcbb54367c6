# The 2D relational choice task: scenes, the coverage rasteriser, the env.
relnav_room(relnav_task2d scene_2d.cpp raster_2d.cpp render_2d.cpp env_2d.cpp)
target_link_libraries(relnav_task2d PUBLIC relnav_env PRIVATE opencv_core opencv_imgproc)
