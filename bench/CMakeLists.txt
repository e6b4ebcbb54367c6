# Benchmarks print tables; they are not tests and assert nothing about time.
add_executable(bench_env_2d bench_env_2d.cpp)
target_include_directories(bench_env_2d PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_env_2d PRIVATE relnav_sim benchmark::benchmark relnav_exe_defaults relnav_warnings)
set_target_properties(bench_env_2d PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

add_executable(bench_policy bench_policy.cpp)
target_include_directories(bench_policy PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_policy PRIVATE relnav_policy benchmark::benchmark relnav_exe_defaults relnav_warnings)
target_precompile_headers(bench_policy PRIVATE ${PROJECT_SOURCE_DIR}/policy/pch.h)
set_target_properties(bench_policy PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

add_executable(bench_render_gl bench_render_gl.cpp)
target_include_directories(bench_render_gl PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_render_gl PRIVATE relnav_sim benchmark::benchmark relnav_exe_defaults relnav_warnings)
set_target_properties(bench_render_gl PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

add_executable(bench_world_3d bench_world_3d.cpp)
target_include_directories(bench_world_3d PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_world_3d PRIVATE relnav_sim benchmark::benchmark relnav_exe_defaults relnav_warnings)
set_target_properties(bench_world_3d PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

add_executable(bench_env_3d bench_env_3d.cpp)
target_include_directories(bench_env_3d PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_env_3d PRIVATE relnav_sim benchmark::benchmark relnav_exe_defaults relnav_warnings)
set_target_properties(bench_env_3d PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

add_executable(bench_file_io bench_file_io.cpp)
target_include_directories(bench_file_io PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_file_io PRIVATE relnav_sim benchmark::benchmark relnav_exe_defaults relnav_warnings)
set_target_properties(bench_file_io PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

add_executable(bench_soak bench_soak.cpp)
target_include_directories(bench_soak PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_soak PRIVATE relnav_policy CLI11::CLI11 relnav_exe_defaults relnav_warnings)
target_precompile_headers(bench_soak PRIVATE ${PROJECT_SOURCE_DIR}/policy/pch.h)
set_target_properties(bench_soak PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

add_executable(bench_allreduce bench_allreduce.cpp)
target_include_directories(bench_allreduce PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_allreduce PRIVATE relnav_policy CLI11::CLI11 relnav_exe_defaults relnav_warnings)
target_precompile_headers(bench_allreduce PRIVATE ${PROJECT_SOURCE_DIR}/policy/pch.h)
set_target_properties(bench_allreduce PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

add_executable(bench_env_explore bench_env_explore.cpp)
target_include_directories(bench_env_explore PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_env_explore PRIVATE relnav_sim benchmark::benchmark relnav_exe_defaults relnav_warnings)
set_target_properties(bench_env_explore PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
