# Scene graph, geometry types and relation rules: pure types and functions,
# no files, no Bullet, GL or LibTorch.
add_library(relnav_graph
  scene_graph.cpp
  relations_2d.cpp
  relations_3d.cpp)
target_include_directories(relnav_graph PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(relnav_graph PRIVATE relnav_warnings)
