add_library(routepref_store database.cpp)
add_library(routepref::store ALIAS routepref_store)
target_link_libraries(routepref_store
  PUBLIC routepref_options
  PRIVATE SQLite::SQLite3 nlohmann_json::nlohmann_json)
