#!/usr/bin/env python3
"""A mutation run: curated plausible bugs, each planted alone in a copy of the source, the
affected targets rebuilt and their tests run. A mutant is killed when a test fails (or times
out). Writes the table to build/mutants/results.md (and prints it); docs/testing.md quotes it.

Usage: scripts/mutants.py [ID ...]   (default: all). Slow: not part of the test command."""
import os, shutil, subprocess, sys, time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
WORK = os.path.join(ROOT, "build", "mutants")
SRC, BUILD = os.path.join(WORK, "src"), os.path.join(WORK, "build")

# (id, file, original text (must occur exactly once), replacement, test binaries, ctest regex,
#  what the bug is)
M = [
 ("G1", "graph/geometry.cpp", "return angle_deg > 0 ? TurnClass::left : TurnClass::right;",
  "return angle_deg < 0 ? TurnClass::left : TurnClass::right;", ["graph_test", "osm_reader_test"], "", "left and right swapped"),
 ("G2", "graph/geometry.cpp", "std::sin(dlat / 2) * std::sin(dlat / 2) +", "std::sin(dlat) * std::sin(dlat / 2) +",
  ["graph_test", "trace_split_test", "map_matcher_test"], "", "haversine: a wrong half angle"),
 ("G3", "graph/features.cpp", "    edge_cost.array() += features.move_cost;\n", "",
  ["maxent_test", "predict_test", "recovery_test"], "", "the move cost dropped from edge costs"),
 ("G4", "graph/shortest_path.cpp", "return transition_cost[t] + edge_cost[a];", "return edge_cost[a];",
  ["graph_test", "predict_test"], "", "shortest paths ignore turn costs"),
 ("G5", "graph/fingerprint.cpp", "        h.add_raw(static_cast<int>(g.turn(ti)));\n", "",
  ["graph_test", "store_test", "pipeline_test"], "", "the fingerprint ignores turn classes"),
 ("G6", "graph/shortest_path.cpp", "[&](auto a, auto b) { return size[a] > size[b]; }",
  "[&](auto a, auto b) { return size[a] < size[b]; }", ["graph_test", "sampler_test"], "", "component 0 is the smallest"),
 ("G7", "graph/edge_search.hpp", "if (key > m_dist[e] + heuristic(e)) continue;  // stale entry",
  "if (key > m_dist[e] + 2 * heuristic(e)) continue;  // stale entry", ["graph_test", "predict_test", "hmm_test"], "",
  "A*: stale entries kept"),
 ("I1", "importers/sumo_net.cpp", 'if (dir == "l" || dir == "L")', 'if (dir == "l")',
  ["sumo_net_test"], "", "SUMO partial left turns read as straight"),
 ("I2", "importers/sumo_net.cpp", "spec.lanes = static_cast<int>(usable.size());",
  "spec.lanes = static_cast<int>(usable.size()) + 1;", ["sumo_net_test"], "", "lanes off by one"),
 ("I3", "importers/osm_reader.cpp", "            way.oneway = -1;", "            way.oneway = 1;",
  ["osm_reader_test"], "", "oneway=-1 driven along the way"),
 ("I4", "importers/osm_reader.cpp", 'if (unit == "mph") return *n * 1.609344;', 'if (unit == "mph") return *n;',
  ["osm_reader_test"], "", "maxspeed in mph read as km/h"),
 ("I5", "importers/trace_readers.cpp", "h * 3600 + mi * 60 + se;", "h * 3600 + mi * 60;",
  ["trace_readers_test"], "", "ISO 8601 seconds dropped"),
 ("I6", "importers/trace_readers.cpp", "(s[i] == '+' ? 1 : -1)", "(s[i] == '+' ? -1 : 1)",
  ["trace_readers_test"], "", "time zone offset of the wrong sign"),
 ("I7", "importers/trace_split.cpp", "if (i + 1 < n && p[i + 1].t - p[i].t > o.max_gap_s) {",
  "if (i + 1 < n && p[i + 1].t - p[i].t > 2 * o.max_gap_s) {", ["trace_split_test"], "", "gaps cut at twice the limit"),
 ("I8", "importers/trip_file.cpp", "std::find(seq.edges.begin(), seq.edges.end() - 1, seq.edges.back()) != seq.edges.end() - 1",
  "false", ["trip_file_test"], "", "trips that pass their destination accepted"),
 ("M1", "matching/map_matcher.cpp", "const auto &p = before[i].at, &q = cands[j].at;",
  "const auto p = tr.xy[t - 1], q = tr.xy[t];", ["map_matcher_test", "sumo_traces_test"], "cli.trace_pipeline",
  "transition between the raw fixes, not the candidates"),
 ("M2", "matching/map_matcher.cpp", "return a.edge == b.edge && b.offset >= a.offset - 2 * sigma_m;",
  "return a.edge == b.edge && b.offset >= a.offset;", ["map_matcher_test"], "", "a stopped car's backward scatter is a loop"),
 ("M3", "matching/map_matcher.cpp", "? uturn_penalty_m", "? 0.0", ["map_matcher_test", "sumo_traces_test"], "",
  "U-turns cost nothing extra"),
 ("M4", "matching/map_matcher.cpp", "return graph.length_m(EdgeIndex(a)) + index.junction_m(t) +",
  "return graph.length_m(EdgeIndex(a)) +", ["map_matcher_test", "sumo_traces_test"], "", "junction distance left out"),
 ("M5", "matching/map_matcher.cpp", "emission.push_back(-0.5 * (c.distance / o.sigma_m) * (c.distance / o.sigma_m));",
  "emission.push_back(-0.5 * (c.distance / o.sigma_m));", ["map_matcher_test", "sumo_traces_test"], "",
  "emission linear, not Gaussian"),
 ("M6", "matching/hmm.cpp", "            alpha[k][j] = a + m_emission[at(k, j)];", "            alpha[k][j] = a;",
  ["hmm_test", "map_matcher_test"], "", "forward pass without emissions"),
 ("M7", "matching/map_matcher.cpp", "if (dt > 0 && d / dt > o.max_speed_mps && d > o.radius_m) {",
  "if (dt > 0 && d / dt > 10 * o.max_speed_mps && d > o.radius_m) {", ["map_matcher_test"], "", "outlier speed limit 10x"),
 ("M8", "matching/map_matcher.cpp", "k-- > 0 && loop <= o.max_loop_m;", "k-- > 0 && loop < 0;",
  ["map_matcher_test"], "", "loops of a stopped car never cut"),
 ("X1", "maxent/likelihood.cpp", "counts[f.edge_columns[c]] += f.edge(edges[i].value(), static_cast<Eigen::Index>(c));",
  "counts[f.edge_columns[c]] += f.edge(edges[i - 1].value(), static_cast<Eigen::Index>(c));",
  ["maxent_test", "recovery_test"], "", "features of the edge left, not entered"),
 ("X2", "maxent/likelihood.cpp", "if (all.joint_expected.size() > 0) result.gradient -= all.joint_expected;",
  "if (all.joint_expected.size() > 0) result.gradient += all.joint_expected;",
  ["maxent_test"], "", "gradient of the joint destinations: expected counts added"),
 ("X11", "maxent/likelihood.cpp", "r.counts -= expected_counts(lik.m_graph, lik.m_features, moves, entries);",
  "r.counts += expected_counts(lik.m_graph, lik.m_features, moves, entries);",
  ["long_trips_test"], "", "gradient of the destinations solved alone: expected counts added"),
 ("X3", "maxent/likelihood.cpp", "r.nll += theta.dot(dest.observed) + lik.m_features.move_cost * dest.moves;",
  "r.nll += theta.dot(dest.observed);", ["maxent_test", "long_trips_test"], "", "NLL without the move cost"),
 ("X4", "maxent/trainer.cpp", "grad = ((ev.gradient + 2 * m_options.l2 * theta) / n).cwiseQuotient(m_scale);",
  "grad = ((ev.gradient + m_options.l2 * theta) / n).cwiseQuotient(m_scale);", ["maxent_test", "pipeline_test"], "",
  "L2 gradient halved"),
 ("X5", "maxent/sampler.cpp", "if ((r -= w) < 0) break;", "if ((r -= w) < 0) continue;",
  ["sampler_test", "maxent_test", "recovery_test"], "", "sampler takes the last move with mass"),
 ("X6", "maxent/path_sums.cpp", "if (!(d > 0) || !std::isfinite(d)) {",
  "if (!std::isfinite(d)) {",
  ["path_sums_test", "maxent_test"], "", "divergent weights reported convergent"),
 ("X7", "maxent/likelihood.cpp", "dest.origins.emplace_back(edges.front().value(), 1.0);",
  "dest.origins.emplace_back(edges.front().value(), 2.0);", ["maxent_test"], "", "a new origin counted twice"),
 ("X8", "maxent/triangular_solves.cpp", "mi[c] = mi[c] * pow2_at_most_1(a - top) - v.m * mj[c] * pow2_at_most_1(t - top);",
  "mi[c] = mi[c] - v.m * mj[c] * pow2_at_most_1(t - top);", ["extended_test", "path_sums_test", "long_trips_test"], "",
  "an Extended sum not rescaled when a larger term arrives"),
 ("X9", "maxent/path_sums.cpp", "m_double_complete = weights_in_range && outcome == Factorisation::complete;",
  "m_double_complete = weights_in_range && outcome != Factorisation::not_convergent;",
  ["path_sums_test", "long_trips_test"], "", "factors in doubles kept although entries fell below their range"),
 ("P1", "predict/destination.cpp", "if (passed[d] || !(from_a > 0) || !(from_b > 0)) continue;",
  "if (!(from_a > 0) || !(from_b > 0)) continue;", ["predict_test"], "", "mass on passed edges"),
 ("P2", "predict/destination.cpp", "alpha * static_cast<double>(counts.size());", "0.0;",
  ["predict_test", "pipeline_test", "evaluation_test"], "", "prior without smoothing in its total"),
 ("P3", "predict/route_model.cpp", "c += m_transition_cost[t->value()] + m_edge_cost[edges[i].value()];",
  "c += m_edge_cost[edges[i].value()];", ["predict_test", "evaluation_test"], "", "route cost without turns"),
 ("P4", "predict/evaluation.cpp", "if (used.count(e)) matched += g.length_m(e);", "if (used.count(e)) matched += 1;",
  ["evaluation_test", "pipeline_test"], "", "distance match counts edges, not metres"),
 ("S1", "store/database.cpp", 'sqlite3_exec(m_db, "ROLLBACK", nullptr, nullptr, nullptr);',
  'sqlite3_exec(m_db, "COMMIT", nullptr, nullptr, nullptr);', ["store_test", "pipeline_test"], "",
  "a failed write committed (no transaction)"),
 ("S2", "store/database.cpp", 'return bucket < 8 ? "train"', 'return bucket < 9 ? "train"', ["store_test"], "",
  "split 90/0/10"),
 ("S3", "store/database.cpp", "add.bind_blob(6, m.weights.data(), m.weights.size() * sizeof(double));",
  "add.bind_blob(6, m.weights.data(), m.weights.size() * sizeof(float));", ["store_test"], "", "weights truncated"),
 ("S4", "store/database.cpp", "    upper.back() = static_cast<char>(upper.back() + 1);\n", "",
  ["store_test", "pipeline_test"], "cli.trips_import", "source prefix range empty: no dedupe"),
 ("B1", "baselines/markov.cpp", "(c.moves[t] + c.alpha) / d[sources[t]];", "c.moves[t] / d[sources[t]];",
  ["baselines_test"], "", "Markov: moves without their smoothing"),
 ("B2", "baselines/apprenticeship.cpp", "            mubar += c * d;\n", "",
  ["baselines_test"], "", "projection: the mixture never moves"),
 ("B3", "baselines/mmp.cpp", "margin * graph.length_m(trip[j]) / length : 0;", "0 : 0;",
  ["baselines_test"], "", "MMP planned without its loss"),
 ("B4", "baselines/mwal.cpp", "((gain.array() / bound + 1) / 2)", "((-gain.array() / bound + 1) / 2)",
  ["baselines_test"], "", "MWAL: nature moves towards the learner's wins"),
 ("B5", "baselines/action.cpp", "                        gq -= p * dq;\n", "",
  ["baselines_test"], "", "action model: gradient without the expected Q"),
 ("B6", "baselines/lp.cpp", "            lp.at_least(optimal, 0);  // a1 is optimal\n", "",
  ["baselines_test"], "", "LP IRL without the optimality constraints"),
 ("B7", "baselines/learch.cpp", "> 0 ? -1.0 : 1.0;", "> 0 ? 1.0 : -1.0;",
  ["baselines_test"], "", "LEARCH boosts the wrong way"),
 ("B8", "baselines/optv.cpp", "                    grad[q] += phi;\n", "",
  ["baselines_test"], "", "OptV: gradient without the observed move"),
 ("B9", "baselines/birl.cpp", "proposal[j] = std::abs(theta[j] + step[j] * normal(rng));",
  "proposal[j] = std::abs(theta[j] + 0.1 * step[j] * normal(rng));", ["baselines_test"], "",
  "BIRL: steps ten times too short"),
 ("X10", "maxent/triangular_solves.cpp", "seeds[q] -= joint_dot<JW>(b, x);", "seeds[q] += joint_dot<JW>(b, x);",
  ["path_sums_test", "maxent_test", "long_trips_test"], "", "the joint solves' seeds with the wrong sign"),
 ("X12", "maxent/path_sums.cpp", "if (ancestor[r] == kNone) ancestor[r] = j, parent[r] = j;",
  "if (ancestor[r] == kNone) ancestor[r] = j;", ["path_sums_test"], "",
  "the elimination tree without parents: the factorisation's groups read each other's columns"),
 ("X13", "maxent/path_sums.cpp", "        most = factor_entries();\n        colamd_made = make_colamd();",
  "        most = factor_entries() / 2;\n        colamd_made = make_colamd();", ["path_sums_test"], "",
  "COLAMD's pattern stopped too early: nested dissection kept where COLAMD's has fewer entries"),
 ("X14", "maxent/path_sums.cpp", "        made[i]->m_ordering = static_cast<Ordering>(at[0]);\n", "",
  ["path_sums_test"], "", "a pattern made by another process without its ordering"),
 ("Q1", "mpi/distributed.cpp", "    m_first += static_cast<std::int64_t>(m_n) + m_size;\n",
  "    m_first += static_cast<std::int64_t>(m_n);\n", [], "cli.mpi",
  "the blocks' queue: the next list starts a ticket per process too early"),
 ("Q2", "maxent/likelihood.cpp", "const std::size_t first = (i - lanes.size()) * kBlock;",
  "const std::size_t first = (i - lanes.size()) * kBlock + 1;", ["maxent_test", "long_trips_test"], "",
  "a block taken from the queue solves the destinations one further on"),
 ("R1", "maxent/path_sums.cpp",
  "for (std::size_t i = split.top.size(); i-- > 0;) {\n            const auto j = split.top[i];\n            seed(",
  "for (std::size_t i = 0; i < split.top.size(); ++i) {\n            const auto j = split.top[i];\n            seed(",
  ["path_sums_test", "maxent_test"], "", "the reverse pass in shares: the top's columns first to last"),
 ("R4", "maxent/path_sums.cpp", "if (split.group_of[p.m_a_row[e]] == mine) count(e, y);", "",
  ["path_sums_test", "maxent_test"], "", "the reverse pass in shares: a top column's counts in a group's rows never made"),
 ("R5", "maxent/path_sums.cpp", "if (split.group_of[p.m_u_row[e]] == top) undo(e, x_bar);", "undo(e, x_bar);",
  ["path_sums_test", "maxent_test"], "",
  "the reverse pass in shares: the top also passes over the groups' rows (which the groups pass over again)"),
 ("F1", "maxent/path_sums.cpp", ": split.l_top_start[k];", ": pat.m_l_start[k + 1];",
  ["path_sums_test", "maxent_test"], "",
  "the factors in shares: a group's part of a top column it does not lead also updates the top's rows"),
 ("F2", "maxent/path_sums.cpp", "        top_u.unpack(v.u);\n", "", ["path_sums_test"], "cli.mpi",
  "the factors in shares: the top columns' entries in the other processes' rows not put back"),
 ("T1", "maxent/path_sums.cpp", "if (at % processes != me) until(at);", "",
  ["path_sums_test"], "", "the top in turns: a column read before it has arrived"),
 ("T2", "maxent/path_sums.cpp", "failed = failed || message[0] == kUnmade;", "",
  ["path_sums_test"], "", "the top in turns: a process that finds a pivot not positive tells no one"),
 ("H1", "maxent/path_sums.cpp", "        lead_l.unpack(v.l);\n", "", ["path_sums_test"], "cli.mpi",
  "the factors in shares: the sums a lead leaves in its top columns' L not put back"),
 ("H2", "maxent/path_sums.cpp", "if (split.lead[i] == top) {", "if (true) {",
  ["path_sums_test", "maxent_test"], "", "the factors in shares: a led top column made afresh from its A column"),
 ("H3", "maxent/path_sums.cpp", "owner[m_u_row[p]] == g) ++p;", "owner[m_u_row[p]] != kNone) ++p;",
  ["path_sums_test", "maxent_test"], "",
  "the split: a lead's run goes on over other groups' rows up to the first top row"),
 ("F3", "maxent/path_sums.cpp", "while (q < m_l_start[j + 1] && owner[m_l_row[q]] == owner[j]) ++q;", "",
  ["path_sums_test", "maxent_test"], "", "the split: every L row of a group column taken for the top's"),
 ("R2", "maxent/likelihood.cpp", "    team.exchange(from);\n", "", ["maxent_test"], "cli.mpi",
  "the lanes' seeds not sent to the other processes"),
 ("R3", "maxent/likelihood.cpp", "for (std::size_t l = 1; l < kLanes; ++l) total.add(lane_seeds[l]);",
  "for (std::size_t l = 2; l < kLanes; ++l) total.add(lane_seeds[l]);",
  ["maxent_test", "long_trips_test"], "", "the second lane's seeds left out of the reverse pass"),
 ("L1", "pipeline/steps.cpp", '":net=" + net.fingerprint +', '":net=" +',
  ["pipeline_test"], "", "the sample key without its network"),
 ("Y1", "maxent/path_sums.cpp", "static_cast<std::uint32_t>(at + 1 - m_l_row.data());",
  "static_cast<std::uint32_t>(at - m_l_row.data());", ["path_sums_test"], "",
  "the pattern's search: an L column pruned before the row it is pruned at"),
 ("Y2", "maxent/path_sums.cpp", "if (at != last && *at == j)", "if (at != last)", ["path_sums_test"], "",
  "the pattern's search: an L column pruned without the pair of entries that allows it"),
 ("Z1", "importers/sumo_net.cpp",
  "        for (const auto& c : m_deferred)\n            read_connection(c.line, c.from, c.to, c.from_lane, c.to_lane, c.dir, false);\n",
  "", ["sumo_net_test"], "", "the SUMO reader: connections that come before their edges dropped"),
 ("Z2", "importers/sumo_net.cpp", 'else if (name == "location" && !m_projection)',
  'else if (name == "location" && !m_projection && m_pending.empty())', ["sumo_net_test"], "",
  "the SUMO reader: a <location> after the edges ignored"),
 ("Z3", "importers/sumo_net.cpp", "read_connection(c.line, c.from,", "read_connection(line(), c.from,",
  ["sumo_net_test"], "", "the SUMO reader: a waiting connection's error at the end of the file"),
 ("Z4", "importers/sumo_net.cpp", "    lane.line = line();\n", "    lane.line = m_edge->line;\n",
  ["sumo_net_test"], "", "the SUMO reader: a lane's errors at its edge's line"),
 ("Z5", "maxent/path_sums.cpp", "maker[i] = kept[i] ? *h : owner(i);", "maker[i] = owner(i);",
  ["path_sums_test"], "", "the orderings at once: the owner's pattern sent whichever was kept"),
 ("R6", "maxent/path_sums.cpp", "split.top.begin(),\n               split.top.end(), std::back_inserter(columns));",
  "split.top.begin(),\n               split.top.begin(), std::back_inserter(columns));", ["maxent_test"], "cli.mpi",
  "the lanes' seeds: the top's columns and rows not sent"),
 ("R7", "maxent/path_sums.cpp", "run(&FactorSeeds::u, p.m_ur_start[first], p.m_ur_start[last]);",
  "run(&FactorSeeds::u, p.m_u_start[first], p.m_u_start[last]);", ["maxent_test"], "cli.mpi",
  "the lanes' seeds: U's sent by columns where they are held by rows"),
 ("R8", "maxent/path_sums.cpp", "            f(v.u, p, last - p);\n", "",
  ["path_sums_test"], "cli.mpi", "the top in turns: a column's U entries in the top's rows not sent"),
 ("N1", "importers/graph_file.cpp", "w.put(g.turn_angle_deg(t));", "w.put(0.0);",
  ["graph_file_test"], "", "saved graphs: the turn angles not saved"),
 ("N2", "importers/graph_file.cpp", "if (saved != crc32_of(all.substr(0, all.size() - sizeof saved)))",
  "if (false)", ["graph_file_test"], "", "saved graphs: the CRC-32 not checked"),
 ("N3", "importers/graph_file.cpp", "saved_for != vclass)", "saved_for.empty())",
  ["graph_file_test"], "", "saved graphs: another vehicle class's read"),
 ("Y3", "maxent/likelihood.cpp", "const auto same = std::find(active.begin(), active.end(), edges);",
  "const auto same = active.end();", ["maxent_test"], "",
  "Likelihood::several: a pattern made again for the same active edges"),
]

def run(cmd, cwd, timeout):
    try:
        p = subprocess.run(cmd, cwd=cwd, shell=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                           timeout=timeout, env=dict(os.environ, SUMO_HOME="/usr/share/sumo"))
        return p.returncode
    except subprocess.TimeoutExpired:
        return "timeout"

def main():
    chosen = [m for m in M if len(sys.argv) == 1 or m[0] in sys.argv[1:]]
    for mid, path, old, new, *_ in M:  # every mutant names one place exactly
        text = open(os.path.join(ROOT, path)).read()
        if text.count(old) != 1:
            sys.exit(f"{mid}: the original text occurs {text.count(old)} times in {path}")
    if os.path.exists(SRC):
        shutil.rmtree(SRC)
    os.makedirs(WORK, exist_ok=True)
    subprocess.run(f"git -C {ROOT} archive HEAD | tar -x -C {WORK} --one-top-level=src", shell=True, check=True)
    if run(f"cmake -S {SRC} -B {BUILD} -DCMAKE_BUILD_TYPE=Release -DROUTEPREF_BUILD_BENCH=OFF", WORK, 600) != 0:
        sys.exit("configure failed")
    print("building the unmutated copy ...", file=sys.stderr)
    if run(f"cmake --build {BUILD} -j2", WORK, 3600) != 0:
        sys.exit("the unmutated copy does not build")
    rows = []
    for mid, path, old, new, tests, cli, what in chosen:
        f = os.path.join(SRC, path)
        original = open(f).read()
        open(f, "w").write(original.replace(old, new))
        t0 = time.time()
        targets = " ".join(tests + (["routepref", "routepref-mpi"] if cli else []))
        built = run(f"cmake --build {BUILD} -j2 --target {targets}", WORK, 1200) == 0
        failed = []
        if built:
            for t in tests:
                if run(f"{BUILD}/tests/{t}", os.path.join(BUILD, "tests"), 600) != 0:
                    failed.append(t)
            if cli and run(f"ctest --test-dir {BUILD} -R '{cli}'", BUILD, 600) != 0:
                failed.append(cli)
        open(f, "w").write(original)
        verdict = "does not compile" if not built else "killed" if failed else "SURVIVED"
        rows.append((mid, path, what, verdict, ", ".join(failed) or "-", time.time() - t0))
        print(f"{mid} {verdict:9} {what} ({', '.join(failed) or 'no test failed'})", file=sys.stderr, flush=True)
    run(f"cmake --build {BUILD} -j2", WORK, 3600)  # leave the copy built unmutated
    killed = sum(r[3] == "killed" for r in rows)
    valid = sum(r[3] != "does not compile" for r in rows)
    lines = [f"{killed} of {valid} mutants killed ({100 * killed / max(valid, 1):.0f} %)", "",
             "| mutant | file | the bug planted | verdict | failing tests |", "| --- | --- | --- | --- | --- |"]
    lines += [f"| {r[0]} | `{r[1]}` | {r[2]} | {r[3]} | {r[4]} |" for r in rows]
    out = "\n".join(lines) + "\n"
    open(os.path.join(WORK, "results.md"), "w").write(out)
    print(out)

if __name__ == "__main__":
    main()
