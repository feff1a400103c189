add_library(routepref_store database.cpp)
target_link_libraries(routepref_store
  PUBLIC routepref_options
  PRIVATE SQLite::SQLite3 nlohmann_json::nlohmann_json)
