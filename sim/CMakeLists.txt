# The simulator, one room per concern (README, "Layout"). Each room is its own
# library, so a third-party engine stays private to the room that uses it:
# assimp to asset/, Bullet to physics/, OSMesa to render/. relnav_sim is all
# of them.
function(relnav_room name)
  add_library(${name} ${ARGN})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE relnav_warnings)
endfunction()

add_subdirectory(base)
add_subdirectory(env)
add_subdirectory(task2d)
add_subdirectory(asset)
add_subdirectory(physics)
add_subdirectory(render)
add_subdirectory(nav)
add_subdirectory(home)
add_subdirectory(task3d)
add_subdirectory(task)
add_subdirectory(io)

add_library(relnav_sim INTERFACE)
target_link_libraries(relnav_sim INTERFACE relnav_base relnav_env relnav_task2d relnav_asset relnav_physics relnav_render
  relnav_nav relnav_home relnav_task3d relnav_task relnav_io)
