add_library(routepref_predict
  destination.cpp
  evaluation.cpp
  route_model.cpp
  sumo_weights.cpp)
target_link_libraries(routepref_predict PUBLIC routepref_maxent routepref_graph)
