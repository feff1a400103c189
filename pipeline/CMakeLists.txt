# The trip-log steps the commands chain: networks with their fingerprint, profiles, sampling,
# matching stored traces, training with its choice of L2, and a stored model opened on its
# network. Below tools/ and sim/; knows the store, the importers and the learners.
add_library(routepref_pipeline
  answers.cpp
  evaluation.cpp
  figures.cpp
  imports.cpp
  kubicka.cpp
  model.cpp
  network.cpp
  profile.cpp
  steps.cpp
  trip_log.cpp)
add_library(routepref::pipeline ALIAS routepref_pipeline)
target_link_libraries(routepref_pipeline PUBLIC
  routepref::baselines routepref::importers routepref::matching routepref::maxent routepref::plot routepref::predict
  routepref::store
  nlohmann_json::nlohmann_json)
