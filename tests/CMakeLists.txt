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


# ---- graph/
routepref_test(graph_test graph_test.cpp)
target_link_libraries(graph_test PRIVATE routepref::graph)

# ---- importers/
routepref_test(sumo_net_test sumo_net_test.cpp)
target_link_libraries(sumo_net_test PRIVATE routepref::importers ZLIB::ZLIB nlohmann_json::nlohmann_json)

routepref_test(graph_file_test graph_file_test.cpp)
target_link_libraries(graph_file_test PRIVATE routepref::importers ZLIB::ZLIB)

routepref_test(duarouter_test duarouter_test.cpp)
target_link_libraries(duarouter_test PRIVATE routepref::importers pugixml::pugixml)

routepref_test(osm_reader_test osm_reader_test.cpp)
target_include_directories(osm_reader_test PRIVATE ${OSMIUM_INCLUDE_DIR})
target_link_libraries(osm_reader_test PRIVATE routepref::importers EXPAT::EXPAT BZip2::BZip2 ZLIB::ZLIB Threads::Threads)

routepref_test(porto_osm_test porto_osm_test.cpp)
target_link_libraries(porto_osm_test PRIVATE routepref::importers pugixml::pugixml)

routepref_test(trip_file_test trip_file_test.cpp)
target_link_libraries(trip_file_test PRIVATE routepref::importers)

routepref_test(trace_readers_test trace_readers_test.cpp)
target_link_libraries(trace_readers_test PRIVATE routepref::importers)

routepref_test(trace_split_test trace_split_test.cpp)
target_link_libraries(trace_split_test PRIVATE routepref::importers)

# ---- matching/
routepref_test(hmm_test hmm_test.cpp)
target_link_libraries(hmm_test PRIVATE routepref::matching)

routepref_test(map_matcher_test map_matcher_test.cpp)
target_link_libraries(map_matcher_test PRIVATE routepref::matching routepref::importers)

routepref_test(sumo_traces_test sumo_traces_test.cpp)
target_link_libraries(sumo_traces_test PRIVATE routepref::matching routepref::importers pugixml::pugixml)

# ---- maxent/
routepref_test(maxent_test maxent_test.cpp)
target_link_libraries(maxent_test PRIVATE routepref::maxent)

routepref_test(path_sums_test path_sums_test.cpp)
target_link_libraries(path_sums_test PRIVATE routepref::maxent)

routepref_test(extended_test extended_test.cpp)
target_link_libraries(extended_test PRIVATE routepref::maxent)
routepref_test(long_trips_test long_trips_test.cpp)
target_link_libraries(long_trips_test PRIVATE routepref::maxent routepref::importers)

routepref_test(sampler_test sampler_test.cpp)
target_link_libraries(sampler_test PRIVATE routepref::maxent)

routepref_test(recovery_test recovery_test.cpp)
target_link_libraries(recovery_test PRIVATE routepref::maxent routepref::importers)

# ---- predict/
routepref_test(predict_test predict_test.cpp)
target_link_libraries(predict_test PRIVATE routepref::predict)

routepref_test(evaluation_test evaluation_test.cpp)
target_link_libraries(evaluation_test PRIVATE routepref::predict routepref::importers)

routepref_test(sumo_weights_test sumo_weights_test.cpp)
target_link_libraries(sumo_weights_test PRIVATE routepref::predict routepref::importers pugixml::pugixml)

# ---- store/
routepref_test(store_test store_test.cpp)
target_link_libraries(store_test PRIVATE routepref::store SQLite::SQLite3)

# ---- pipeline/
routepref_test(pipeline_test pipeline_test.cpp)
target_link_libraries(pipeline_test PRIVATE routepref::pipeline)

# ---- sim/ (the only test binaries that link libsumo, through routepref::sim)
routepref_test(validation_test validation_test.cpp)
target_link_libraries(validation_test PRIVATE routepref::validation)

routepref_test(sim_harness_test sim_harness_test.cpp)
target_link_libraries(sim_harness_test PRIVATE routepref::sim pugixml::pugixml)

# ---- tools/: the command line
# The real binary on real files (sections below add their commands' tests).
set(RP $<TARGET_FILE:routepref>)
set(DRT /usr/share/sumo/tools/game/DRT/osm.net.xml)
set(A10KW /usr/share/sumo/tools/game/A10KW/osm.net.xml)
set(CROSS ${PROJECT_SOURCE_DIR}/data/cross.net.xml)
set(PROFILE ${PROJECT_SOURCE_DIR}/data/profiles/cautious.json)

# net-info, route
add_test(NAME cli.net_info_json COMMAND ${RP} net-info --net ${PROJECT_SOURCE_DIR}/data/cross.net.xml --json)
set_tests_properties(cli.net_info_json PROPERTIES
  PASS_REGULAR_EXPRESSION "\"edges\": 9,.*\"total_length_m\": 894.4")
add_test(NAME cli.net_info_exclude_class COMMAND ${RP} net-info --net ${CROSS} --exclude-class service --json)
set_tests_properties(cli.net_info_exclude_class PROPERTIES PASS_REGULAR_EXPRESSION "\"edges\": 8,")
# values and the exit code (tests/cli_expect.sh), not a word in the output: on the hand-written
# cross the fastest route from WC to CN is the left turn, 95 m + 95 m
set(EXPECT ${PROJECT_SOURCE_DIR}/tests/cli_expect.sh)
add_test(NAME cli.route_time COMMAND ${EXPECT}
  "r['routes'][0]['edges'] == ['WC', 'CN'] and abs(r['routes'][0]['length_m'] - 190) < 1e-9 and r['from'] == {'edge': 'WC', 'snap_m': 0.0} and r['geojson']['type'] == 'FeatureCollection'"
  ${RP} route --net ${PROJECT_SOURCE_DIR}/data/cross.net.xml --cost time --from WC --to CN)
# snapped to the points it was given (within 150 m), at least the straight-line 1.47 km long
add_test(NAME cli.route_lonlat COMMAND ${EXPECT}
  "len(r['features']) == 1 and r['features'][0]['geometry']['type'] == 'LineString' and abs(r['features'][0]['geometry']['coordinates'][0][0] - 13.52) < 0.002 and abs(r['features'][0]['geometry']['coordinates'][0][1] - 52.43) < 0.0014 and abs(r['features'][0]['geometry']['coordinates'][-1][0] - 13.54) < 0.002 and abs(r['features'][0]['geometry']['coordinates'][-1][1] - 52.435) < 0.0014 and 1470 < r['features'][0]['properties']['length_m'] < 4000"
  ${RP} route --net ${DRT} --from 13.5200,52.4300 --to 13.5400,52.4350 --format geojson)
# the DRT network saved (--save) and read back: net-info says the same of both, all but the name
add_test(NAME cli.net_info_save COMMAND sh -c
  "D=$<TARGET_FILE_DIR:routepref>/cli_drt; rm -f $D.*; ${RP} net-info --net ${DRT} --save $D.rpgraph --json > $D.xml.json && ${RP} net-info --net $D.rpgraph --json > $D.rpgraph.json && /usr/bin/python3 -c \"import json, sys; a, b = (json.load(open(f)) for f in sys.argv[1:]); n = a.pop('net'), b.pop('net'); assert a == b and a['edges'] == 740 and n[1].endswith('.rpgraph'), (a, b); print('same')\" $D.xml.json $D.rpgraph.json")
set_tests_properties(cli.net_info_save PROPERTIES PASS_REGULAR_EXPRESSION "\nsame\n$")
add_test(NAME cli.net_info_save_name COMMAND ${RP} net-info --net ${CROSS} --save cross.graph)
set_tests_properties(cli.net_info_save_name PROPERTIES
  PASS_REGULAR_EXPRESSION "--save cross.graph: name it NAME.rpgraph")
add_test(NAME cli.malformed_net COMMAND ${RP} net-info --net ${PROJECT_SOURCE_DIR}/tests/fixtures/bad_length.net.xml)
set_tests_properties(cli.malformed_net PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli.malformed_net_message COMMAND ${RP} net-info --net ${PROJECT_SOURCE_DIR}/tests/fixtures/bad_length.net.xml)
set_tests_properties(cli.malformed_net_message PROPERTIES
  PASS_REGULAR_EXPRESSION "bad_length.net.xml:5: <lane> attribute length='abc' is not a number")

# trips, traces, match
# the same file under three paths: its three trips are stored once
add_test(NAME cli.trips_import COMMAND sh -c
  "D=$<TARGET_FILE_DIR:routepref>/cli_trips.db; rm -f $D*; cd ${PROJECT_SOURCE_DIR}/tests/fixtures && ${RP} trips import --net ${CROSS} --db $D ${PROJECT_SOURCE_DIR}/tests/fixtures/cross_trips.txt && ${RP} trips import --net ${CROSS} --db $D cross_trips.txt ./cross_trips.txt && sqlite3 $D 'SELECT COUNT(*) FROM trips'")
set_tests_properties(cli.trips_import PROPERTIES
  PASS_REGULAR_EXPRESSION "\"imported\":3,\"skipped_files\":0}.*\"imported\":0,\"skipped_files\":2}.*\n3\n")
add_test(NAME cli.trips_import_bad COMMAND ${RP} trips import --net ${CROSS}
  --db ${CMAKE_CURRENT_BINARY_DIR}/cli_bad.db ${PROJECT_SOURCE_DIR}/tests/fixtures/cross_trips_bad.txt)
set_tests_properties(cli.trips_import_bad PROPERTIES
  PASS_REGULAR_EXPRESSION "cross_trips_bad.txt:3: no transition from 'CE' to 'CN'")
add_test(NAME cli.trips_import_bad_exit COMMAND ${RP} trips import --net ${CROSS}
  --db ${CMAKE_CURRENT_BINARY_DIR}/cli_bad_exit.db ${PROJECT_SOURCE_DIR}/tests/fixtures/cross_trips_bad.txt)
set_tests_properties(cli.trips_import_bad_exit PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli.trace_pipeline COMMAND ${PROJECT_SOURCE_DIR}/tests/trace_pipeline.sh ${RP}
  ${PROJECT_SOURCE_DIR}/tests/fixtures)
set_tests_properties(cli.trace_pipeline PROPERTIES PASS_REGULAR_EXPRESSION "trace pipeline ok")

# train, model, route/destination/eval with a model
add_test(NAME cli.interrupted_training COMMAND ${PROJECT_SOURCE_DIR}/tests/interrupted_training.sh ${RP} ${PROFILE})
set_tests_properties(cli.interrupted_training PROPERTIES
  ENVIRONMENT SUMO_HOME=/usr/share/sumo PASS_REGULAR_EXPRESSION "database valid, model intact")
add_test(NAME cli.model_other_network_refused COMMAND sh -c
  "D=$<TARGET_FILE_DIR:routepref>/cli_refuse.db; rm -f $D*; ${RP} sample --net ${A10KW} --profile ${PROFILE} --trips 100 --db $D && ${RP} train --net ${A10KW} --model x --l2 0 --db $D && ${RP} route --net ${DRT} --model x --db $D --from 13.52,52.43 --to 13.54,52.435")
set_tests_properties(cli.model_other_network_refused PROPERTIES
  PASS_REGULAR_EXPRESSION "model 'x' was trained on network [0-9a-f]+ \\(.*A10KW/osm.net.xml\\) for vClass passenger, not on")
# standard errors: stored with the model, shown by `model show`; on 500 trips of the decisive
# drivers each true weight lies within 3 standard errors of its estimate
add_test(NAME cli.model_standard_errors COMMAND sh -c
  "D=$<TARGET_FILE_DIR:routepref>/cli_se.db; rm -f $D*; ${RP} sample --net ${DRT} --profile ${PROJECT_SOURCE_DIR}/data/profiles/decisive.json --trips 500 --seed 3 --db $D >/dev/null 2>&1 && ${RP} train --net ${DRT} --model p --l2 0 --db $D >/dev/null 2>&1 && ${EXPECT} 'len(r[\"metrics\"][\"standard_errors\"]) == len(r[\"features\"]) and all(abs(r[\"weights\"][f] - t) <= 3 * dict(zip(r[\"features\"], r[\"metrics\"][\"standard_errors\"]))[f] for f, t in {\"travel_time\": 0.5, \"traffic_light\": 5.0, \"class_residential\": 4.0, \"turn_left\": 6.0, \"turn_right\": 2.0, \"turn_uturn\": 15.0}.items())' ${RP} model show p --json --db $D && ${RP} model show p --db $D")
set_tests_properties(cli.model_standard_errors PROPERTIES ENVIRONMENT SUMO_HOME=/usr/share/sumo
  PASS_REGULAR_EXPRESSION "ok.*feature +weight +std. error +95 % interval.*class_service +1 +- +not identified by the trips\n +turn_left +6[.][0-9]+ +0[.][0-9]+ +\\[[0-9.]+, [0-9.]+\\]\n")
# sample, train, then route, destination and eval with the model: each command's exit code and
# values (the trips follow the profile, so the model's routes come closer than the fastest)
add_test(NAME cli.predict_commands COMMAND sh -c
  "D=$<TARGET_FILE_DIR:routepref>/cli_predict.db; rm -f $D*; ${RP} sample --net ${DRT} --profile ${PROFILE} --trips 300 --db $D >/dev/null && ${RP} train --net ${DRT} --model p --l2 0 --db $D >/dev/null && ${EXPECT} '1 <= len(r[\"features\"]) <= 3 and all(f[\"geometry\"][\"type\"] == \"LineString\" for f in r[\"features\"]) and all(0 < f[\"properties\"][\"probability\"] <= 1 for f in r[\"features\"]) and sum(f[\"properties\"][\"probability\"] for f in r[\"features\"]) <= 1 + 1e-9 and [f[\"properties\"][\"rank\"] for f in r[\"features\"]] == list(range(1, len(r[\"features\"]) + 1))' ${RP} route --model p --db $D --from 13.5200,52.4300 --to 13.5400,52.4350 -k 3 --format geojson && ${EXPECT} 'len(r[\"observed\"]) >= 3 and len(r[\"top\"]) == 3 and all(r[\"top\"][i][\"probability\"] >= r[\"top\"][i + 1][\"probability\"] for i in range(2)) and sum(t[\"probability\"] for t in r[\"top\"]) <= 1 + 1e-9 and sum(a[\"probability\"] for a in r[\"areas\"]) <= 1 + 1e-9 and all(t[\"edge\"] not in r[\"observed\"][:-1] for t in r[\"top\"])' ${RP} destination --model p --db $D --trace ${PROJECT_SOURCE_DIR}/tests/fixtures/drt_trace.txt -k 3 && ${RP} eval --model p --db $D --out $D.eval.json >/dev/null && ${EXPECT} 'r[\"n\"] > 0 and [m[\"method\"] for m in r[\"routes\"]] == [\"model\", \"shortest_time\", \"shortest_distance\"] and all(0 <= m[\"distance_match\"] <= 1 for m in r[\"routes\"]) and r[\"routes\"][0][\"distance_match\"] > r[\"routes\"][1][\"distance_match\"] and r[\"routes\"][0][\"nll_per_trip\"] > 0 and len(r[\"destinations\"]) == 12 and all(d[\"top1\"] <= d[\"top5\"] for d in r[\"destinations\"] if d[\"method\"] != \"here\") and all(d[\"top1\"] is None for d in r[\"destinations\"] if d[\"method\"] == \"here\") and [m[\"method\"] for m in r[\"next_edges\"]] == [\"model\", \"fastest\"] and r[\"next_edges\"][0][\"accuracy\"] > r[\"next_edges\"][1][\"accuracy\"]' cat $D.eval.json")
# the learners of baselines/: train --learner, eval --learners, a stored model as in memory
add_test(NAME cli.learners COMMAND ${PROJECT_SOURCE_DIR}/tests/learners_check.sh ${RP} ${DRT}
  ${PROJECT_SOURCE_DIR}/data/profiles/decisive.json $<TARGET_FILE_DIR:routepref>/learners_check)
set_tests_properties(cli.learners PROPERTIES ENVIRONMENT SUMO_HOME=/usr/share/sumo
  PASS_REGULAR_EXPRESSION "learners ok")
add_test(NAME cli.vclass_model COMMAND ${PROJECT_SOURCE_DIR}/tests/vclass_model.sh ${RP}
  ${PROJECT_SOURCE_DIR}/tests/fixtures)
set_tests_properties(cli.vclass_model PROPERTIES PASS_REGULAR_EXPRESSION "bus: [0-9]+ test trips")
add_test(NAME cli.porto_real_trips COMMAND ${PROJECT_SOURCE_DIR}/tests/porto_real_trips.sh ${RP}
  ${PROJECT_SOURCE_DIR}/../shared)
set_tests_properties(cli.porto_real_trips PROPERTIES
  PASS_REGULAR_EXPRESSION "porto real trips (ok|skipped)")

# the HTTP server on loopback: its answers against the command line's, hostile requests, SIGTERM
add_test(NAME cli.serve COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/serve_check.py ${RP}
  ${DRT} ${PROFILE} $<TARGET_FILE_DIR:routepref>/serve_check)
set_tests_properties(cli.serve PROPERTIES PASS_REGULAR_EXPRESSION "serve ok" TIMEOUT 300)

# malloc's 2 MB pages: the program starts itself again once with glibc's tunable, read from
# the running server's environment (tools::tune_malloc)
add_test(NAME cli.malloc_tuning COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/malloc_tuning_check.py
  ${RP} ${DRT} ${PROFILE} $<TARGET_FILE_DIR:routepref>/malloc_tuning_check)
set_tests_properties(cli.malloc_tuning PROPERTIES PASS_REGULAR_EXPRESSION "malloc tuning ok" TIMEOUT 120)

# the server's map page in headless Chromium: no route drawn before, the learned one after
add_test(NAME cli.browser COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/browser_check.py
  ${RP} ${DRT} ${PROFILE} $<TARGET_FILE_DIR:routepref>/browser_check)
set_tests_properties(cli.browser PROPERTIES PASS_REGULAR_EXPRESSION "browser ok" TIMEOUT 300)

# training over MPI processes: 1, 2 and 4 processes give routepref train's model to the bit
add_test(NAME cli.mpi COMMAND ${PROJECT_SOURCE_DIR}/tests/mpi_check.sh ${RP}
  $<TARGET_FILE:routepref-mpi> ${DRT} ${PROJECT_SOURCE_DIR}/data/profiles/decisive.json
  $<TARGET_FILE_DIR:routepref>/mpi_check)
set_tests_properties(cli.mpi PROPERTIES PASS_REGULAR_EXPRESSION "mpi ok" TIMEOUT 600)

# the figures from the command line: SVG read back by an XML parser, PNG decoded
add_test(NAME cli.plot COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/plot_check.py ${RP}
  ${DRT} ${PROJECT_SOURCE_DIR}/data/profiles/decisive.json $<TARGET_FILE_DIR:routepref>/plot_check)
set_tests_properties(cli.plot PROPERTIES PASS_REGULAR_EXPRESSION "plot ok" TIMEOUT 300)

# simulate, validate, demo
# simulate twice: the second adds nothing; validate's verdict on a small run of decisive drivers
add_test(NAME cli.simulate_validate COMMAND sh -c
  "D=$<TARGET_FILE_DIR:routepref>/cli_validate.db; rm -f $D*; ${RP} simulate --net ${DRT} --profile ${PROJECT_SOURCE_DIR}/data/profiles/decisive.json --vehicles 50 --db $D 2>/dev/null && ${RP} simulate --net ${DRT} --profile ${PROJECT_SOURCE_DIR}/data/profiles/decisive.json --vehicles 50 --db $D 2>/dev/null && ${RP} validate --net ${DRT} --profile ${PROJECT_SOURCE_DIR}/data/profiles/decisive.json --vehicles 500 --db $D --out $D.json 2>/dev/null")
set_tests_properties(cli.simulate_validate PROPERTIES ENVIRONMENT SUMO_HOME=/usr/share/sumo
  PASS_REGULAR_EXPRESSION "\"already_stored\": false.*\"already_stored\": true.*driven in SUMO.*verdict: the learned preferences reproduce the drivers'")
add_test(NAME cli.demo COMMAND ${PROJECT_SOURCE_DIR}/tests/demo_check.sh ${RP} ${PROFILE})
set_tests_properties(cli.demo PROPERTIES ENVIRONMENT SUMO_HOME=/usr/share/sumo)

# ---- plot/
routepref_test(plot_test plot_test.cpp)
target_link_libraries(plot_test PRIVATE routepref::plot routepref::importers pugixml::pugixml)

# ---- hostile input and files (issue 19): readers, networks, profiles, the store
routepref_test(hostile_input_test hostile_input_test.cpp)
target_link_libraries(hostile_input_test PRIVATE routepref::importers routepref::pipeline routepref::store ZLIB::ZLIB nlohmann_json::nlohmann_json Threads::Threads)

# faults and concurrent use of one database, row counts checked before and after
foreach(part concurrent killed full_disk)
  add_test(NAME cli.faults_${part} COMMAND ${PROJECT_SOURCE_DIR}/tests/faults_check.sh ${RP}
    $<TARGET_FILE:routepref-sim> ${PROFILE} ${part})
endforeach()
set_tests_properties(cli.faults_concurrent PROPERTIES PASS_REGULAR_EXPRESSION "concurrent use ok" TIMEOUT 300)
set_tests_properties(cli.faults_killed PROPERTIES PASS_REGULAR_EXPRESSION "killed steps ok" TIMEOUT 300)
set_tests_properties(cli.faults_full_disk PROPERTIES PASS_REGULAR_EXPRESSION "full disk ok" SKIP_RETURN_CODE 77)
# the same profile name and seed with other weights is another draw: refused, nothing added
add_test(NAME cli.sample_other_weights_refused COMMAND sh -c
  "D=$<TARGET_FILE_DIR:routepref>/cli_weights.db; rm -f $D*; sed 's/\"turn_left\": 1.2/\"turn_left\": 2.5/' ${PROFILE} > $D.json && ${RP} sample --net ${DRT} --profile ${PROFILE} --trips 50 --db $D >/dev/null 2>&1 && ${RP} sample --net ${DRT} --profile ${PROFILE} --trips 50 --db $D 2>/dev/null | grep -q '\"added\":0' && ! ${RP} sample --net ${DRT} --profile $D.json --trips 50 --db $D && test $(sqlite3 $D 'SELECT count(*) FROM trips') = 50")
set_tests_properties(cli.sample_other_weights_refused PROPERTIES
  PASS_REGULAR_EXPRESSION "profile 'cautious' was sampled on this network with seed 1 and 50 trips before, with other weights")

# ---- serve/: the query parser
routepref_test(query_test query_test.cpp)
target_link_libraries(query_test PRIVATE routepref::serve)

# ---- baselines/
routepref_test(baselines_test baselines_test.cpp)
target_link_libraries(baselines_test PRIVATE routepref::baselines)
