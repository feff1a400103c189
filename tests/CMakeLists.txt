find_package(GTest REQUIRED)
include(GoogleTest)

function(routepref_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    ROUTEPREF_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
    ROUTEPREF_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ROUTEPREF_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
  gtest_discover_tests(${name} PROPERTIES ENVIRONMENT SUMO_HOME=/usr/share/sumo
                       DISCOVERY_TIMEOUT 30)
endfunction()

routepref_test(graph_test graph_test.cpp)
target_link_libraries(graph_test PRIVATE routepref_graph)

routepref_test(sumo_net_test sumo_net_test.cpp)
target_link_libraries(sumo_net_test PRIVATE routepref_importers ZLIB::ZLIB nlohmann_json::nlohmann_json)

routepref_test(duarouter_test duarouter_test.cpp)
target_link_libraries(duarouter_test PRIVATE routepref_importers pugixml::pugixml)

# CLI smoke tests: the real binary on real files.
set(RP $<TARGET_FILE:routepref>)
set(DRT /usr/share/sumo/tools/game/DRT/osm.net.xml)
add_test(NAME cli.net_info_json COMMAND ${RP} net-info --net ${PROJECT_SOURCE_DIR}/data/cross.net.xml --json)
set_tests_properties(cli.net_info_json PROPERTIES
  PASS_REGULAR_EXPRESSION "\"edges\": 9,.*\"total_length_m\": 894.4")
add_test(NAME cli.route_time COMMAND ${RP} route --net ${PROJECT_SOURCE_DIR}/data/cross.net.xml
  --cost time --from WC --to CN)
set_tests_properties(cli.route_time PROPERTIES
  PASS_REGULAR_EXPRESSION "\"edges\": \\[[^]]*\"WC\",[^]]*\"CN\"[^]]*\\].*\"type\": \"FeatureCollection\"")
add_test(NAME cli.route_lonlat COMMAND ${RP} route --net ${DRT} --from 13.5200,52.4300
  --to 13.5400,52.4350 --format geojson)
set_tests_properties(cli.route_lonlat PROPERTIES PASS_REGULAR_EXPRESSION "\"LineString\"")
add_test(NAME cli.malformed_net COMMAND ${RP} net-info --net ${PROJECT_SOURCE_DIR}/tests/fixtures/bad_length.net.xml)
set_tests_properties(cli.malformed_net PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli.malformed_net_message COMMAND ${RP} net-info --net ${PROJECT_SOURCE_DIR}/tests/fixtures/bad_length.net.xml)
set_tests_properties(cli.malformed_net_message PROPERTIES
  PASS_REGULAR_EXPRESSION "bad_length.net.xml:5: <lane> attribute length=\"abc\" is not a number")

routepref_test(maxent_test maxent_test.cpp)
target_link_libraries(maxent_test PRIVATE routepref_maxent)

routepref_test(recovery_test recovery_test.cpp)
target_link_libraries(recovery_test PRIVATE routepref_maxent routepref_importers)
