# The command line: option parsing and printing only; the work is in pipeline/ and sim/.
add_library(routepref_commands OBJECT
  cli.cpp
  match_commands.cpp
  model_commands.cpp
  net_commands.cpp
  plot_commands.cpp
  predict_commands.cpp
  serve_commands.cpp
  trip_commands.cpp)
target_link_libraries(routepref_commands PUBLIC routepref::pipeline routepref::serve CLI11::CLI11)
# --version of every binary: the project's version in CMakeLists.txt
target_compile_definitions(routepref_commands PUBLIC ROUTEPREF_VERSION="${PROJECT_VERSION}")

# routepref: everything that does not run SUMO; hands simulate/validate/demo to routepref-sim.
add_executable(routepref main.cpp)
target_link_libraries(routepref PRIVATE routepref_commands)

# routepref-sim: the same command line plus the sub-commands that run SUMO (links libsumo).
add_executable(routepref-sim main.cpp sim_commands.cpp)
target_compile_definitions(routepref-sim PRIVATE ROUTEPREF_SIMULATION)
target_link_libraries(routepref-sim PRIVATE routepref_commands routepref::validation)

# routepref-mpi: `train` over MPI processes (mpirun -np N routepref-mpi train ...).
add_executable(routepref-mpi mpi_main.cpp)
target_link_libraries(routepref-mpi PRIVATE routepref_commands routepref::mpi)
