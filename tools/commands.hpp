#pragma once
// The sub-commands of `routepref`. main.cpp owns the parser (CLI11); each command takes
// its validated options and returns the process exit code. Results go to stdout, progress
// and problems to stderr.
#include <optional>
#include <string>
#include <vector>

namespace routepref::tools {

struct NetInfoOptions {
    std::string net;
    std::string vclass = "passenger";
    bool json = false;
};
int net_info(const NetInfoOptions& o);

struct RouteOptions {
    std::string net;
    std::string vclass = "passenger";
    std::string cost = "time";  // time | length
    std::string from, to;       // EDGE or LON,LAT
    std::string format = "json";  // json | geojson
};
int route(const RouteOptions& o);

}  // namespace routepref::tools
