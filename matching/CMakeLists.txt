# HMM map matching: candidate search (R-tree), the lattice (Viterbi, forward-backward) and the
# matcher that drives them with the graph's bounded search.
add_library(routepref_matching
  candidates.cpp
  hmm.cpp
  map_matcher.cpp)
add_library(routepref::matching ALIAS routepref_matching)
target_link_libraries(routepref_matching PUBLIC routepref::graph Boost::headers)
