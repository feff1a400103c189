
add_executable(gradient_bench gradient_bench.cpp)
target_link_libraries(gradient_bench PRIVATE routepref::maxent routepref::importers
  nlohmann_json::nlohmann_json ZLIB::ZLIB)

find_package(benchmark REQUIRED)  # Google Benchmark, where a benchmark times functions

add_executable(import_bench import_bench.cpp)
target_link_libraries(import_bench PRIVATE routepref::importers pugixml::pugixml EXPAT::EXPAT
  benchmark::benchmark)
add_executable(query_bench query_bench.cpp)
target_link_libraries(query_bench PRIVATE routepref::predict routepref::importers benchmark::benchmark)

add_executable(porto_match porto_match.cpp)
target_link_libraries(porto_match PRIVATE routepref::matching routepref::importers nlohmann_json::nlohmann_json)

add_executable(se_bootstrap se_bootstrap.cpp)
target_link_libraries(se_bootstrap PRIVATE routepref::maxent routepref::importers routepref::pipeline
  nlohmann_json::nlohmann_json)
