add_executable(occamview main.cpp scene_commands.cpp grid_commands.cpp run_commands.cpp experiment_commands.cpp)
target_link_libraries(occamview PRIVATE occamview_experiment occamview_episode occamview_sim occamview_planning CLI11::CLI11 nlohmann_json::nlohmann_json)
occamview_warnings(occamview)
