"""routepref plot from the command line, on a model trained on DRT: every kind as SVG that an
XML parser reads, with the expected elements; PNG that decodes (tests/png.py) to the figure's
size and is not blank; bad requests fail with a message and a non-zero exit.
Usage: plot_check.py ROUTEPREF DRT_NET PROFILE WORKDIR"""
import json, os, shutil, subprocess, sys
import xml.etree.ElementTree as ET

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import png

rp, net, profile, work = sys.argv[1:5]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
db = os.path.join(work, "plot.db")
env = dict(os.environ, SUMO_HOME="/usr/share/sumo")


def run(*args, ok=True):
    p = subprocess.run([rp, *args], capture_output=True, text=True, env=env, timeout=300)
    if ok and p.returncode != 0:
        sys.exit(f"{' '.join(args)} failed ({p.returncode}): {p.stderr[-2000:]}")
    return p


run("sample", "--net", net, "--profile", profile, "--trips", "300", "--db", db)
run("train", "--net", net, "--model", "p", "--db", db, "--validation-history")
run("eval", "--model", "p", "--db", db, "--out", os.path.join(work, "eval.json"))
ns = "{http://www.w3.org/2000/svg}"


def svg(kind, *extra):
    out = os.path.join(work, kind + ".svg")
    run("plot", kind, "--db", db, "--out", out, *extra)
    root = ET.parse(out).getroot()
    assert root.tag == ns + "svg", root.tag
    assert root.find(ns + "title").text, "no title"
    return root


def group(root, gid):
    for g in root.iter(ns + "g"):
        if g.get("id") == gid:
            return g
    raise AssertionError(f"no group {gid}")


costs = svg("costs", "--model", "p")
legend = {r.get("fill") for r in group(costs, "legend").iter(ns + "rect")}
edges = list(group(costs, "edges").iter(ns + "path"))
assert len(edges) > 500, len(edges)
assert all(p.get("stroke") in legend for p in edges), "an edge colour outside the legend"
assert len({p.get("stroke") for p in edges}) >= 3, "costs all in one class"
group(costs, "scale-bar")

route = svg("route", "--model", "p", "--from", "13.5200,52.4300", "--to", "13.5400,52.4350")
assert len(list(group(route, "routes").iter(ns + "path"))) == 2  # model and fastest
labels = [t.text for t in group(route, "legend").iter(ns + "text")]
assert any(l.startswith("model: p = ") and l.endswith(" km") for l in labels), labels

dest = svg("destination", "--model", "p", "--trip", "1", "--fraction", "0.5")
assert len(list(group(dest, "posterior").iter(ns + "path"))) > 0
assert len(list(group(dest, "observed").iter(ns + "path"))) == 1

training = svg("training", "--model", "p")
model = json.loads(run("model", "show", "p", "--db", db, "--json").stdout)
runs = len(model["metrics"]["history"])
lines = sum(len(list(group(training, f"panel-{i}").iter(ns + "path"))) for i in (1, 2, 3))
assert runs >= 1 and lines == 3 * runs, (runs, lines)

weights = svg("weights", "--model", "p", "--profile", profile)
bars = [r for r in group(weights, "weights").iter(ns + "rect") if r.get("class") == "bar"]
truth = [l for l in group(weights, "weights").iter(ns + "line") if l.get("class") == "truth"]
assert len(bars) == len(model["features"]) and len(truth) == 6, (len(bars), len(truth))

ev = svg("eval", "--report", os.path.join(work, "eval.json"))
assert len([r for r in group(ev, "bars").iter(ns + "rect") if r.get("class") == "bar"]) == 9

# PNG: decodes, the figure's size, not blank
out = os.path.join(work, "costs.png")
run("plot", "costs", "--db", db, "--model", "p", "--out", out)
w, h, rows = png.decode(out)
assert (w, h) == (900, 700), (w, h)
colours = {px for row in rows[::7] for px in row[::7]}
assert len(colours) > 10, f"{len(colours)} colours: blank?"

# bad requests
for args, words in [(["plot", "costs", "--db", db, "--model", "nope", "--out", out], "nope"),
                    (["plot", "costs", "--db", db, "--model", "p", "--out", out + ".gif"], ".svg or .png"),
                    (["plot", "route", "--db", db, "--model", "p", "--out", out], "--trip"),
                    (["plot", "destination", "--db", db, "--model", "p", "--trip", "999999",
                      "--out", out], "999999")]:
    p = run(*args, ok=False)
    assert p.returncode != 0 and words in p.stderr, (args, p.returncode, p.stderr)
print("plot ok")
