# Files: PNG encoders, graph JSON and Graphviz pictures, the
# episode and scene files of both tasks.
relnav_room(relnav_io graph_json.cpp graph_picture.cpp episode_io_2d.cpp episode_io_3d.cpp)
target_link_libraries(relnav_io PUBLIC relnav_task2d relnav_task3d nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::GVC opencv_core opencv_imgproc opencv_imgcodecs)
