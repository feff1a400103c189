add_library(routepref_maxent
  likelihood.cpp)
target_link_libraries(routepref_maxent PUBLIC routepref_graph PRIVATE OpenMP::OpenMP_CXX)
