# The relnav Python package: relnav/*.py around the pybind11 module _core,
# which links the simulator (relnav_sim) and nothing of LibTorch. Built into
# ${CMAKE_BINARY_DIR}/python/relnav, so PYTHONPATH=build/python imports it;
# `cmake --install` puts it under RELNAV_PYTHON_INSTALL_DIR of the prefix.
# The interpreter is found in the top-level CMakeLists.txt.
set(RELNAV_PYTHON_DIR ${PROJECT_BINARY_DIR}/python/relnav)
pybind11_add_module(relnav_python_core MODULE NO_EXTRAS core_module.cpp)
set_target_properties(relnav_python_core PROPERTIES OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${RELNAV_PYTHON_DIR} CXX_VISIBILITY_PRESET hidden)
target_include_directories(relnav_python_core PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(relnav_python_core PRIVATE relnav_sim relnav_warnings)

set(RELNAV_PYTHON_SOURCES __init__.py envs.py spaces.py graph.py)
foreach(f ${RELNAV_PYTHON_SOURCES})
  configure_file(relnav/${f} ${RELNAV_PYTHON_DIR}/${f} COPYONLY)
endforeach()

set(RELNAV_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
  "Where cmake --install puts the relnav package, relative to the prefix")
install(TARGETS relnav_python_core LIBRARY DESTINATION ${RELNAV_PYTHON_INSTALL_DIR}/relnav)
list(TRANSFORM RELNAV_PYTHON_SOURCES PREPEND relnav/)
install(FILES ${RELNAV_PYTHON_SOURCES} DESTINATION ${RELNAV_PYTHON_INSTALL_DIR}/relnav)
# The 3D meshes travel with an installed package (relnav/__init__.py points
# RELNAV_ASSETS at them); the build tree's module reads the source tree's.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/assets/ DESTINATION ${RELNAV_PYTHON_INSTALL_DIR}/relnav/assets
  FILES_MATCHING PATTERN "*.obj" PATTERN "*.mtl" PATTERN "*.json")
