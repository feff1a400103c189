add_library(routepref_maxent
  information.cpp
  likelihood.cpp
  move_cost.cpp
  path_sums.cpp
  sampler.cpp
  trainer.cpp)
add_library(routepref::maxent ALIAS routepref_maxent)
target_include_directories(routepref_maxent PRIVATE ${LBFGSPP_INCLUDE_DIR})
target_link_libraries(routepref_maxent PUBLIC routepref::graph PRIVATE OpenMP::OpenMP_CXX ${METIS_LIBRARY})
