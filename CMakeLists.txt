cmake_minimum_required(VERSION 3.22)
project(relnav VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(RELNAV_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(RELNAV_BUILD_TESTS "Build the test suite" ON)
option(RELNAV_BUILD_BENCH "Build the benchmarks" ON)
# A sanitized module would need the sanitizer runtime preloaded into Python.
option(RELNAV_BUILD_PYTHON "Build the relnav Python package (pybind11)" ON)
if(RELNAV_SANITIZE)
  set(RELNAV_BUILD_PYTHON OFF)
endif()

# Warnings apply to our targets only; third-party headers come in as SYSTEM.
add_library(relnav_warnings INTERFACE)
target_compile_options(relnav_warnings INTERFACE -Wall -Wextra)

# Link relnav_exe_defaults into every executable.
add_library(relnav_exe_defaults INTERFACE)
if(RELNAV_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  target_sources(relnav_exe_defaults INTERFACE ${PROJECT_SOURCE_DIR}/cmake/sanitizer_defaults.cpp)
endif()

find_package(Threads REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)  # LibTorch's own runtime; policy/ sets its per-thread count
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(PkgConfig REQUIRED)
pkg_check_modules(GVC REQUIRED IMPORTED_TARGET libgvc)
find_package(Torch REQUIRED)
if(RELNAV_BUILD_PYTHON)
  # Debian's interpreter, the one its python3-numpy / python3-torch belong
  # to, unless Python_EXECUTABLE names another.
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.6 CONFIG REQUIRED)
endif()

add_subdirectory(graph)
add_subdirectory(sim)
add_subdirectory(assets)
add_subdirectory(policy)
add_subdirectory(experiments)
add_subdirectory(cli)
if(RELNAV_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(RELNAV_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

if(RELNAV_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
