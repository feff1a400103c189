add_library(routepref_importers
  graph_file.cpp
  kubicka.cpp
  network.cpp
  osm_reader.cpp
  trace_readers.cpp
  trace_split.cpp
  sumo_net.cpp
  trip_file.cpp)
add_library(routepref::importers ALIAS routepref_importers)
target_include_directories(routepref_importers PRIVATE ${OSMIUM_INCLUDE_DIR})
target_link_libraries(routepref_importers
  PUBLIC routepref::graph Boost::headers
  PRIVATE pugixml::pugixml ZLIB::ZLIB PROJ::proj EXPAT::EXPAT BZip2::BZip2 Threads::Threads)
