# World specs and the Bullet simulation of them. Debian's BulletConfig.cmake
# gives its include folder relative to BULLET_ROOT_DIR and no imported targets.
relnav_room(relnav_physics world_spec.cpp world_3d.cpp)
find_package(Bullet REQUIRED)
target_include_directories(relnav_physics SYSTEM PRIVATE ${BULLET_ROOT_DIR}/${BULLET_INCLUDE_DIR})
target_link_libraries(relnav_physics PUBLIC relnav_asset PRIVATE BulletDynamics BulletCollision LinearMath)
