# Data-parallel training over MPI processes (Open MPI); only routepref-mpi links it.
add_library(routepref_mpi distributed.cpp)
add_library(routepref::mpi ALIAS routepref_mpi)
target_link_libraries(routepref_mpi PUBLIC routepref::maxent MPI::MPI_CXX)
