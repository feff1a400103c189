add_executable(routepref
  common.cpp
  main.cpp
  net_commands.cpp)
target_link_libraries(routepref PRIVATE routepref_importers CLI11::CLI11 nlohmann_json::nlohmann_json)
