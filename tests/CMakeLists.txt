include(GoogleTest)

# Tests mirror the source folders: tests/graph for graph/, tests/sim for sim/...
add_executable(relnav_core_tests
  graph/test_scene_graph.cpp
  graph/test_relations_2d.cpp
  graph/test_graph_json.cpp
  graph/test_graph_picture.cpp
  sim/test_rng.cpp
  sim/test_thread_pool.cpp
  sim/test_raster_2d.cpp
  sim/test_env_2d.cpp
  sim/test_batched_env.cpp
  sim/test_file_io.cpp)
target_include_directories(relnav_core_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(relnav_core_tests PRIVATE relnav_sim opencv_core opencv_imgcodecs
  GTest::gtest_main relnav_exe_defaults relnav_warnings)
gtest_discover_tests(relnav_core_tests DISCOVERY_TIMEOUT 60)

add_executable(relnav_cli_tests cli/test_cli.cpp)
target_include_directories(relnav_cli_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(relnav_cli_tests PRIVATE relnav_sim nlohmann_json::nlohmann_json
  GTest::gtest_main relnav_exe_defaults relnav_warnings)
target_compile_definitions(relnav_cli_tests PRIVATE RELNAV_BIN="$<TARGET_FILE:relnav>")
add_dependencies(relnav_cli_tests relnav)
gtest_discover_tests(relnav_cli_tests DISCOVERY_TIMEOUT 60)

add_executable(relnav_policy_tests
  policy/test_graph_batch.cpp
  policy/test_scatter.cpp
  policy/test_resnet.cpp
  policy/test_hgt.cpp
  policy/test_pooling.cpp
  policy/test_model.cpp
  policy/test_ppo.cpp
  policy/test_trainer.cpp)
target_include_directories(relnav_policy_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(relnav_policy_tests PRIVATE relnav_policy GTest::gtest_main relnav_exe_defaults relnav_warnings)
target_precompile_headers(relnav_policy_tests PRIVATE ${PROJECT_SOURCE_DIR}/policy/pch.h)
gtest_discover_tests(relnav_policy_tests DISCOVERY_TIMEOUT 120)
