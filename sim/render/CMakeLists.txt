# Off-screen OpenGL through OSMesa (GL entry points from OSMesaGetProcAddress,
# one driver copy per rendering thread) and the bridge from a World3D to it.
relnav_room(relnav_render gl_functions.cpp render_gl.cpp world_renderer.cpp)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
target_link_libraries(relnav_render PUBLIC relnav_physics Threads::Threads PRIVATE PkgConfig::OSMESA ${CMAKE_DL_LIBS})
