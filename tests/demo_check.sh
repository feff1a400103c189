#!/usr/bin/env bash
# The demo as a newcomer runs it, checked by value: it must exit 0, match nearly all of the
# true routes' length, converge, and give every weight back within 25 % (600 drivers: the
# rare U-turns and right turns are the noisiest; the recovery test holds the library to 10 %)
# with cosine >= 0.99 (travel_time 10x too large gives 0.969); its figures are SVG documents.
set -euo pipefail
RP=$(realpath "$1"); PROFILE=$(realpath "$2")
export SUMO_HOME=/usr/share/sumo
dir=$(mktemp -d); trap 'rm -rf "$dir"' EXIT
"$RP" demo --profile "$PROFILE" --vehicles 600 --db "$dir/demo.db" --figures "$dir/fig" \
  >"$dir/out.txt" 2>"$dir/err.txt" ||
  { cat "$dir/err.txt"; exit 1; }
/usr/bin/python3 - "$dir/out.txt" "$dir/fig" <<'PY'
import os, re, sys
import xml.etree.ElementTree as ET
text = open(sys.argv[1]).read()
# the figures: every one an SVG document; the weights with the six true values marked
figures = sorted(os.listdir(sys.argv[2]))
assert figures == ["costs.svg", "destination.svg", "eval.svg", "route.svg", "training.svg",
                   "weights.svg"], figures
for f in figures:
    assert ET.parse(os.path.join(sys.argv[2], f)).getroot().tag.endswith("svg"), f
weights = ET.parse(os.path.join(sys.argv[2], "weights.svg")).getroot()
assert sum(1 for l in weights.iter("{http://www.w3.org/2000/svg}line")
           if l.get("class") == "truth") == 6
print(text)
matched = float(re.search(r"map matching found ([0-9.]+)", text).group(1))
assert matched >= 0.98, f"matched {matched}"
assert "training: converged" in text, "training did not converge"
rows = re.findall(r"^(\w+) +([0-9.]+) +([0-9.]+)$", text, re.M)
assert len(rows) == 6, rows
for name, true, learned in rows:
    assert abs(float(learned) - float(true)) <= 0.25 * float(true), (name, true, learned)
cosine = float(re.search(r"cosine\(learned, true\) +([0-9.]+)", text).group(1))
assert cosine >= 0.99, f"cosine {cosine}"
print("demo ok")
PY
