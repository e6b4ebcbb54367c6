# Worlds, tasks, rendering, batched stepping, and the files they write.
add_library(relnav_sim
  scene_2d.cpp
  raster_2d.cpp
  render_2d.cpp
  env_2d.cpp
  thread_pool.cpp
  batched_env.cpp
  file_io.cpp
  episode_io_2d.cpp)
target_include_directories(relnav_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(relnav_sim
  PUBLIC relnav_graph Threads::Threads
  PRIVATE opencv_core opencv_imgproc opencv_imgcodecs relnav_warnings)
