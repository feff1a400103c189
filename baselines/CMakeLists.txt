# The other learners of inverse RL, behind one interface (learner.hpp); above maxent/, below
# predict/ and pipeline/.
add_library(routepref_baselines
  action.cpp
  apprenticeship.cpp
  birl.cpp
  learch.cpp
  learner.cpp
  lp.cpp
  markov.cpp
  mmp.cpp
  mwal.cpp
  optv.cpp
  planning.cpp)
add_library(routepref::baselines ALIAS routepref_baselines)
target_include_directories(routepref_baselines PRIVATE ${LBFGSPP_INCLUDE_DIR} ${GLPK_INCLUDE_DIR})
target_link_libraries(routepref_baselines PUBLIC routepref::maxent routepref::graph
  nlohmann_json::nlohmann_json PRIVATE OpenMP::OpenMP_CXX ${GLPK_LIBRARY})
