# The generator of the committed asset files (OBJ, MTL, catalog.json). It is
# built, not run, by the build: tests/sim/asset/test_asset_catalog.cpp reruns it into a
# temporary folder and checks the committed files match byte for byte.
add_executable(relnav_make_assets make_assets.cpp)
target_link_libraries(relnav_make_assets PRIVATE nlohmann_json::nlohmann_json
  relnav_exe_defaults relnav_warnings)
