# The figures: SVG written with pugixml (maps of a road graph, charts).
add_library(routepref_plot
  figures.cpp
  svg.cpp)
add_library(routepref::plot ALIAS routepref_plot)
target_link_libraries(routepref_plot PUBLIC routepref::graph pugixml::pugixml)
