add_library(routepref_importers
  network.cpp
  sumo_net.cpp
  trip_file.cpp)
target_link_libraries(routepref_importers
  PUBLIC routepref_graph
  PRIVATE pugixml::pugixml ZLIB::ZLIB PROJ::proj)
