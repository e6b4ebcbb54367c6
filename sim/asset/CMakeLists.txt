# Meshes and the asset catalog. Meshes load through assimp; RELNAV_ASSETS_DIR
# is the source tree's assets/ folder, the default when $RELNAV_ASSETS is unset.
relnav_room(relnav_asset mesh.cpp asset_catalog.cpp vocabulary_3d.cpp)
find_package(assimp REQUIRED)
target_link_libraries(relnav_asset PUBLIC relnav_graph PRIVATE relnav_base assimp::assimp)
target_compile_definitions(relnav_asset PRIVATE RELNAV_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
