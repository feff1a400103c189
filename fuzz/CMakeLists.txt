# One libFuzzer binary per reader, all from fuzz_readers.cpp (see there); `fuzz_all` builds
# them. pipeline/profile.cpp and serve/query.cpp are compiled in directly: the profile reader
# and the server's query parser need nothing else of the pipeline and the server.
set(ROUTEPREF_FUZZ_TARGETS sumo_net osm_xml csv_traces gpx fcd porto_csv trip_file kubicka profile
  query)
add_custom_target(fuzz_all)
foreach(name ${ROUTEPREF_FUZZ_TARGETS})
  string(TOUPPER ${name} upper)
  add_executable(fuzz_${name} fuzz_readers.cpp ${PROJECT_SOURCE_DIR}/pipeline/profile.cpp
    ${PROJECT_SOURCE_DIR}/serve/query.cpp)
  target_compile_definitions(fuzz_${name} PRIVATE ROUTEPREF_FUZZ_${upper}
    ROUTEPREF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_include_directories(fuzz_${name} PRIVATE ${OSMIUM_INCLUDE_DIR})
  target_link_libraries(fuzz_${name} PRIVATE routepref::importers routepref::graph
    nlohmann_json::nlohmann_json)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzz_all fuzz_${name})
endforeach()
