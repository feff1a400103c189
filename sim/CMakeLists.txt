# The SUMO harness: the only library that links libsumo (about 0.3 s of start-up for every
# process that loads it), so only binaries that simulate pay for it.
add_library(routepref_sim harness.cpp)
target_link_libraries(routepref_sim PUBLIC routepref_options PRIVATE ${LIBSUMO_TARGET})
add_library(routepref::sim ALIAS routepref_sim)

# The validation experiment: simulation, the pipeline's steps and the verdict.
add_library(routepref_validation validation.cpp)
add_library(routepref::validation ALIAS routepref_validation)
target_link_libraries(routepref_validation PUBLIC routepref::sim routepref::pipeline)
