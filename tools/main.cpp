// routepref: the command-line tool. Parsing and validation live here (CLI11 generates the
// help); each sub-command is one library call in tools/*_commands.cpp.
#include <CLI/CLI.hpp>
#include <exception>
#include <functional>
#include <iostream>

#include "tools/commands.hpp"

using namespace routepref::tools;

int main(int argc, char** argv) {
    CLI::App app{"routepref: learn drivers' route preferences from the routes they drove"};
    app.set_version_flag("--version", "routepref 0.1.0");
    app.require_subcommand(1);
    std::function<int()> run;

    NetInfoOptions info;
    auto* ni = app.add_subcommand("net-info", "Counts, length, bounding box, components, features");
    ni->add_option("--net", info.net, "network file (.net.xml, .net.xml.gz)")
        ->required()->check(CLI::ExistingFile);
    ni->add_option("--vclass", info.vclass, "vehicle class whose edges are kept")
        ->capture_default_str();
    ni->add_flag("--json", info.json, "machine-readable output");
    ni->callback([&] { run = [&] { return net_info(info); }; });

    RouteOptions ro;
    auto* rt = app.add_subcommand("route", "Shortest route between two edges or points");
    rt->add_option("--net", ro.net, "network file")->required()->check(CLI::ExistingFile);
    rt->add_option("--vclass", ro.vclass, "vehicle class")->capture_default_str();
    rt->add_option("--cost", ro.cost, "what to minimise")
        ->check(CLI::IsMember({"time", "length"}))->capture_default_str();
    rt->add_option("--from", ro.from, "origin: EDGE or LON,LAT")->required();
    rt->add_option("--to", ro.to, "destination: EDGE or LON,LAT")->required();
    rt->add_option("--format", ro.format, "json (route with GeoJSON inside) or geojson")
        ->check(CLI::IsMember({"json", "geojson"}))->capture_default_str();
    rt->callback([&] { run = [&] { return route(ro); }; });

    CLI11_PARSE(app, argc, argv);
    try {
        return run();
    } catch (const std::exception& e) {
        std::cerr << "routepref: " << e.what() << "\n";
        return 1;
    }
}
