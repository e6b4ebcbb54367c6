# Benchmarks print tables; they are not tests and assert nothing about time.
add_executable(bench_env_2d bench_env_2d.cpp)
target_include_directories(bench_env_2d PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_env_2d PRIVATE relnav_sim benchmark::benchmark relnav_warnings)
set_target_properties(bench_env_2d PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
