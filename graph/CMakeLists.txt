add_library(routepref_graph
  features.cpp
  fingerprint.cpp
  geometry.cpp
  landmarks.cpp
  road_class.cpp
  road_graph.cpp
  shortest_path.cpp)
add_library(routepref::graph ALIAS routepref_graph)
target_link_libraries(routepref_graph PUBLIC routepref_options Eigen3::Eigen Boost::headers
  PRIVATE OpenMP::OpenMP_CXX)
