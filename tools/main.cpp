// routepref: the command-line tool. Each tools/*_commands.cpp registers its sub-commands
// (CLI11 parses, validates and writes the help); each sub-command is a few library calls.
//
// The same file builds two binaries. `routepref-sim` (ROUTEPREF_SIMULATION defined) also has
// the sub-commands that run SUMO (simulate, validate, demo) and links libsumo; `routepref`
// does not link it (libsumo costs every process 0.2 s and 60 MB of shared libraries) and
// hands those sub-commands to routepref-sim beside it.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstring>
#include <exception>
#include <filesystem>
#include <iostream>

#include "tools/cli.hpp"

using namespace routepref::tools;

namespace {

const Registration kCommands[] = {add_net_commands,   add_trip_commands,    add_match_commands,
                                  add_model_commands, add_predict_commands, add_serve_commands,
                                  add_plot_commands};
[[maybe_unused]] const char* const kSimulationCommands[] = {"simulate", "validate", "demo"};

#ifndef ROUTEPREF_SIMULATION
// Runs routepref-sim from this binary's folder with the same arguments; returns only on error.
int run_simulation_binary(char** argv) {
    std::error_code ec;
    const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
    const auto sim = (ec ? std::filesystem::path(argv[0]) : self).parent_path() / "routepref-sim";
    execv(sim.c_str(), argv);
    std::cerr << "routepref: " << argv[1] << " runs in " << sim.string()
              << ", which could not be started: " << std::strerror(errno) << "\n";
    return 1;
}
#endif

}  // namespace

int main(int argc, char** argv) {
    tune_malloc(argv);
#ifndef ROUTEPREF_SIMULATION
    for (const char* c : kSimulationCommands)
        if (argc > 1 && std::strcmp(argv[1], c) == 0) return run_simulation_binary(argv);
#endif
    CLI::App app{"routepref: learn drivers' route preferences from the routes they drove"};
    app.set_version_flag("--version", "routepref " ROUTEPREF_VERSION);
    app.require_subcommand(1);
    Runner run;
    for (const auto add : kCommands) add(app, run);
#ifdef ROUTEPREF_SIMULATION
    add_sim_commands(app, run);
#else
    std::string footer = "Run by routepref-sim (SUMO, libsumo):";
    for (const char* c : kSimulationCommands) footer += std::string(" ") + c;
    app.footer(footer + " (see routepref-sim --help)");
#endif
    CLI11_PARSE(app, argc, argv);
    try {
        return run();
    } catch (const std::exception& e) {
        std::cerr << "routepref: " << e.what() << "\n";
        return 1;
    }
}
