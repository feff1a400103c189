#pragma once
// What each figure of `routepref plot` and of validate/demo --figures shows of a stored model
// (plot/figures.hpp draws it), and where it goes: .svg as written, .png through rsvg-convert
// (Debian's librsvg2-bin).
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/model.hpp"
#include "pipeline/profile.hpp"

namespace routepref::pipeline {

// The network coloured by learned cost relative to travel time, the costliest turns marked.
std::string costs_figure(const OpenModel& m);
// The model's most likely route and the fastest between two edges, and the driven trip when
// there is one (its first and last edges are the endpoints then), with probabilities and
// lengths in the legend.
std::string route_figure(const OpenModel& m, const std::vector<graph::EdgeIndex>& driven,
                         graph::EdgeIndex from, graph::EdgeIndex to);
// The trip so far and the destination posterior after it.
std::string destination_figure(const OpenModel& m, const std::vector<graph::EdgeIndex>& observed);
// Loss, gradient norm and validation NLL per iteration of each λ, from the stored history.
std::string training_figure(const store::ModelRow& model);
// The weights with 95 % intervals from the observed information on the train split, and the
// true weights when the drivers' profile is known.
std::string weights_figure(const OpenModel& m, const std::optional<Profile>& truth);
// The routes' distance match, share >= 90 % and exact match per method of an `eval` report.
std::string eval_figure(const nlohmann::json& report);

// A stored trip by id, as edges of the model's network; throws naming the id when absent.
std::vector<graph::EdgeIndex> stored_trip(const OpenModel& m, std::int64_t id);

// The figures of a validate or demo run into `dir` (made where missing): costs.svg,
// route.svg and destination.svg (the first test trip; its first half for the destination),
// training.svg, weights.svg (with the truth) and eval.svg. Returns the files written.
std::vector<std::string> write_model_figures(const std::string& dir, const OpenModel& m,
                                             const std::optional<Profile>& truth,
                                             const nlohmann::json& eval_report);

// Writes an SVG to `path`: .svg as it is, .png converted with rsvg-convert. Throws naming the
// file (or the missing converter).
void write_figure(const std::string& path, const std::string& svg);

}  // namespace routepref::pipeline
