add_library(routepref_maxent
  information.cpp
  likelihood.cpp
  move_cost.cpp
  path_sums.cpp
  sampler.cpp
  trainer.cpp)
add_library(routepref::maxent ALIAS routepref_maxent)
# The triangular solves, built for the x86-64 baseline and for AVX2 (triangular_solves.hpp).
foreach(kernels baseline avx2)
  add_library(routepref_solves_${kernels} OBJECT triangular_solves.cpp)
  target_compile_definitions(routepref_solves_${kernels} PRIVATE ROUTEPREF_KERNELS=${kernels})
  target_link_libraries(routepref_solves_${kernels} PRIVATE routepref::graph)
  target_sources(routepref_maxent PRIVATE $<TARGET_OBJECTS:routepref_solves_${kernels}>)
endforeach()
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")  # elsewhere both are the baseline build
  target_compile_options(routepref_solves_avx2 PRIVATE -mavx2)
endif()
target_include_directories(routepref_maxent PRIVATE ${LBFGSPP_INCLUDE_DIR})
target_link_libraries(routepref_maxent PUBLIC routepref::graph PRIVATE OpenMP::OpenMP_CXX ${METIS_LIBRARY})
