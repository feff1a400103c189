add_library(routepref_predict
  destination.cpp
  evaluation.cpp
  route_model.cpp
  sumo_weights.cpp)
add_library(routepref::predict ALIAS routepref_predict)
target_link_libraries(routepref_predict PUBLIC routepref::maxent routepref::graph
  nlohmann_json::nlohmann_json)
