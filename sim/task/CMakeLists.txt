# The task choice: one config naming the task and its settings, its key table,
# and the env factory.
relnav_room(relnav_task config_values.cpp task_config.cpp)
target_link_libraries(relnav_task PUBLIC relnav_task2d relnav_task3d nlohmann_json::nlohmann_json)
