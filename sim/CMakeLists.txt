# Worlds, tasks, rendering, batched stepping, and the files they write.
add_library(relnav_sim
  scene_2d.cpp
  raster_2d.cpp
  render_2d.cpp
  env_2d.cpp
  thread_pool.cpp
  batched_env.cpp
  file_io.cpp
  episode_io_2d.cpp
  nav_grid.cpp
  mesh.cpp
  asset_catalog.cpp
  render_gl.cpp
  gl_functions.cpp
  world_3d.cpp
  scene_3d.cpp
  episode_io_3d.cpp
  env_3d.cpp)
target_include_directories(relnav_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(relnav_sim
  PUBLIC relnav_graph Threads::Threads
  PRIVATE opencv_core opencv_imgproc opencv_imgcodecs relnav_warnings)

# Off-screen OpenGL (render_gl.cpp); GL entry points come from OSMesaGetProcAddress.
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
target_link_libraries(relnav_sim PRIVATE PkgConfig::OSMESA)

# Asset meshes (asset_catalog.cpp) load through assimp; RELNAV_ASSETS_DIR is the
# source tree's assets/ folder, the default when $RELNAV_ASSETS is unset.
find_package(assimp REQUIRED)
target_link_libraries(relnav_sim PRIVATE assimp::assimp)
target_compile_definitions(relnav_sim PRIVATE RELNAV_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")

# The 3D world's physics (world_3d.cpp). Debian's BulletConfig.cmake gives its
# include folder relative to BULLET_ROOT_DIR and no imported targets.
find_package(Bullet REQUIRED)
target_include_directories(relnav_sim SYSTEM PRIVATE ${BULLET_ROOT_DIR}/${BULLET_INCLUDE_DIR})
target_link_libraries(relnav_sim PRIVATE BulletDynamics BulletCollision LinearMath)
