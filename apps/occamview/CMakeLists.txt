add_executable(occamview main.cpp)
target_link_libraries(occamview PRIVATE occamview_sim CLI11::CLI11 nlohmann_json::nlohmann_json)
occamview_warnings(occamview)
