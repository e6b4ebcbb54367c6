include(GoogleTest)

# Tests mirror the source folders: tests/graph for graph/, tests/sim/<room> for sim/<room>/...
add_executable(relnav_core_tests
  graph/test_scene_graph.cpp
  graph/test_relations_2d.cpp
  graph/test_relations_3d.cpp
  sim/io/test_graph_json.cpp
  sim/io/test_graph_picture.cpp
  sim/base/test_rng.cpp
  sim/asset/test_mesh.cpp
  sim/asset/test_asset_catalog.cpp
  sim/base/test_thread_pool.cpp
  sim/task2d/test_raster_2d.cpp
  sim/task2d/test_env_2d.cpp
  sim/env/test_batched_env.cpp
  sim/env/test_evaluation.cpp
  sim/base/test_json_strict.cpp
  sim/base/test_file_io.cpp
  sim/base/test_system_memory.cpp
  sim/nav/test_nav_grid.cpp
  sim/home/test_home_layout.cpp
  sim/task/test_task_config.cpp)
target_include_directories(relnav_core_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(relnav_core_tests PRIVATE relnav_sim opencv_core opencv_imgcodecs
  GTest::gtest_main relnav_exe_defaults relnav_warnings)
gtest_discover_tests(relnav_core_tests DISCOVERY_TIMEOUT 60)
# test_asset_catalog.cpp reruns the asset generator and compares with assets/.
target_compile_definitions(relnav_core_tests PRIVATE
  RELNAV_MAKE_ASSETS_BIN="$<TARGET_FILE:relnav_make_assets>"
  RELNAV_SOURCE_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
add_dependencies(relnav_core_tests relnav_make_assets)

# The OSMesa renderer: its own executable, so the core suite needs no GL context.
add_executable(relnav_gl_tests sim/render/test_render_gl.cpp)
target_include_directories(relnav_gl_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(relnav_gl_tests PRIVATE relnav_sim GTest::gtest_main relnav_exe_defaults relnav_warnings)
# Mesa's one leaked framebuffer per context is suppressed in cmake/sanitizer_defaults.cpp.
gtest_discover_tests(relnav_gl_tests DISCOVERY_TIMEOUT 60)

# The Bullet world and the 3D scene generator (renders through OSMesa, like relnav_gl_tests).
add_executable(relnav_world_tests sim/physics/test_world_3d.cpp sim/task3d/test_scene_3d.cpp sim/task3d/test_env_3d.cpp sim/task3d/test_oracle_3d.cpp
  sim/task3d/test_baseline_3d.cpp sim/task3d/test_home_scene_3d.cpp sim/home/test_home_world.cpp)
target_include_directories(relnav_world_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(relnav_world_tests PRIVATE relnav_sim opencv_core opencv_imgproc opencv_imgcodecs
  GTest::gtest_main relnav_exe_defaults relnav_warnings)
# Golden images and other fixtures live beside the tests that read them.
target_compile_definitions(relnav_world_tests PRIVATE RELNAV_FIXTURES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/sim/task3d/fixtures")
gtest_discover_tests(relnav_world_tests DISCOVERY_TIMEOUT 60)

add_executable(relnav_cli_tests cli/test_cli.cpp cli/test_cli_sweep.cpp cli/test_cli_record.cpp cli/test_cli_3d.cpp
  cli/test_cli_explore.cpp
  cli/test_cli_distributed.cpp cli/test_cli_slurm.cpp)
target_include_directories(relnav_cli_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(relnav_cli_tests PRIVATE relnav_sim nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs opencv_videoio
  GTest::gtest_main relnav_exe_defaults relnav_warnings)
target_compile_definitions(relnav_cli_tests PRIVATE RELNAV_BIN="$<TARGET_FILE:relnav>"
  RELNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(relnav_cli_tests relnav)
gtest_discover_tests(relnav_cli_tests DISCOVERY_TIMEOUT 60)

# The error contract per flag and per key, in process through the CLI library;
# the --nproc launcher's wait on its workers.
add_executable(relnav_cli_fuzz_tests cli/test_cli_fuzz.cpp cli/test_workers.cpp)
target_include_directories(relnav_cli_fuzz_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(relnav_cli_fuzz_tests PRIVATE relnav_cli GTest::gtest_main relnav_exe_defaults relnav_warnings)
target_precompile_headers(relnav_cli_fuzz_tests PRIVATE ${PROJECT_SOURCE_DIR}/policy/pch.h)
gtest_discover_tests(relnav_cli_fuzz_tests DISCOVERY_TIMEOUT 60)

add_executable(relnav_policy_tests
  policy/test_graph_batch.cpp
  policy/test_scatter.cpp
  policy/test_resnet.cpp
  policy/test_hgt.cpp
  policy/test_pooling.cpp
  policy/test_model.cpp
  policy/test_ppo.cpp
  policy/test_train_config.cpp
  policy/test_trainer.cpp
  policy/test_torch_runtime.cpp
  policy/test_distributed.cpp)
target_include_directories(relnav_policy_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(relnav_policy_tests PRIVATE relnav_policy GTest::gtest_main relnav_exe_defaults relnav_warnings)
target_precompile_headers(relnav_policy_tests PRIVATE ${PROJECT_SOURCE_DIR}/policy/pch.h)
target_compile_definitions(relnav_policy_tests PRIVATE RELNAV_SANITIZED=$<BOOL:${RELNAV_SANITIZE}>)
gtest_discover_tests(relnav_policy_tests DISCOVERY_TIMEOUT 120)

# The Python package (pytest), one test per file, run by the interpreter the
# module was built for, against the build tree's package and relnav binary.
if(RELNAV_BUILD_PYTHON)
  foreach(name env vector_env graph examples install)
    add_test(NAME python_${name} COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
      ${CMAKE_CURRENT_SOURCE_DIR}/python/test_${name}.py)
    set_tests_properties(python_${name} PROPERTIES ENVIRONMENT
      "PYTHONPATH=${PROJECT_BINARY_DIR}/python;RELNAV_BIN=$<TARGET_FILE:relnav>;RELNAV_BUILD_DIR=${PROJECT_BINARY_DIR};PYTHONDONTWRITEBYTECODE=1")
  endforeach()
endif()

# The sweep file's parser, the Slurm script writer and the report's
# statistics, in process through the experiments library.
add_executable(relnav_experiments_tests
  experiments/test_sweep_file.cpp
  experiments/test_slurm_script.cpp
  experiments/test_report_stats.cpp
  experiments/test_video.cpp)
target_include_directories(relnav_experiments_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(relnav_experiments_tests PRIVATE RELNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(relnav_experiments_tests PRIVATE relnav_experiments GTest::gtest_main relnav_exe_defaults
  relnav_warnings)
target_precompile_headers(relnav_experiments_tests PRIVATE ${PROJECT_SOURCE_DIR}/policy/pch.h)
gtest_discover_tests(relnav_experiments_tests DISCOVERY_TIMEOUT 60)

# The benchmark scripts' shared clock and bank (bench/benchmark_lib.sh).
add_test(NAME bench_benchmark_lib COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bench/test_benchmark_lib.sh
  ${PROJECT_SOURCE_DIR})
