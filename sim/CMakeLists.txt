# The SUMO harness: the only library that links libsumo (about 0.3 s of start-up for every
# process that loads it), so only binaries that simulate pay for it.
add_library(routepref_sim harness.cpp)
target_link_libraries(routepref_sim PUBLIC routepref_options PRIVATE ${LIBSUMO_TARGET})
