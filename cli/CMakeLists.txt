# The relnav command line: a thin layer over the libraries. The commands are a
# library so that tests can run the very parser main() runs, in process.
add_library(relnav_cli STATIC run_cli.cpp cmd_env2d.cpp cmd_scene3d.cpp cmd_env3d.cpp cmd_train.cpp workers.cpp cmd_sweep.cpp
  cmd_attention.cpp cmd_record.cpp)
target_include_directories(relnav_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(relnav_cli PUBLIC relnav_sim relnav_policy relnav_experiments CLI11::CLI11
  PRIVATE opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio relnav_warnings)
# cmd_train.cpp sees LibTorch through policy/; the header is precompiled once.
target_precompile_headers(relnav_cli PRIVATE ${PROJECT_SOURCE_DIR}/policy/pch.h)

add_executable(relnav main.cpp)
target_link_libraries(relnav PRIVATE relnav_cli relnav_exe_defaults relnav_warnings)
set_target_properties(relnav PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
