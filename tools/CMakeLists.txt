add_executable(routepref
  common.cpp
  main.cpp
  match_commands.cpp
  pipeline.cpp
  model_commands.cpp
  net_commands.cpp
  predict_commands.cpp
  sim_commands.cpp
  trace_commands.cpp)
target_link_libraries(routepref PRIVATE
  routepref_importers routepref_maxent routepref_predict routepref_store routepref_sim CLI11::CLI11 nlohmann_json::nlohmann_json)
