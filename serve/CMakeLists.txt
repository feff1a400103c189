# The HTTP query server: routes, destinations, nearest roads and models over HTTP with
# cpp-httplib (a compiled library on Debian: its pkg-config file supplies the feature macros the
# library was built with). Above pipeline/; the command line's `serve` starts it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

add_library(routepref_serve server.cpp query.cpp)
add_library(routepref::serve ALIAS routepref_serve)
target_link_libraries(routepref_serve PUBLIC routepref::pipeline PRIVATE routepref::plot PkgConfig::HTTPLIB
  Threads::Threads)
