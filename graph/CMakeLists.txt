# Scene graph, relation rules, graph files and pictures. No Bullet, GL or LibTorch.
add_library(relnav_graph
  scene_graph.cpp
  relations_2d.cpp
  relations_3d.cpp
  graph_json.cpp
  graph_picture.cpp)
target_include_directories(relnav_graph PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(relnav_graph
  PUBLIC nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::GVC relnav_warnings)
