#!/usr/bin/python3
"""Oracle for the SUMO importer tests: car edges and car transitions as sumolib counts them.

Prints one JSON object {"edges": N, "transitions": M}. Edges: normal edges (no function)
that allow the vehicle class; transitions: pairs (e, e') with e' in
e.getAllowedOutgoing(vclass) and e' itself such an edge.
"""
import json
import os
import sys

sys.path.append(os.path.join(os.environ.get("SUMO_HOME", "/usr/share/sumo"), "tools"))
import sumolib  # noqa: E402

net_file, vclass = sys.argv[1], (sys.argv[2] if len(sys.argv) > 2 else "passenger")
net = sumolib.net.readNet(net_file, withInternal=False)
edges = [e for e in net.getEdges(withInternal=False) if e.allows(vclass)]
ids = {e.getID() for e in edges}
transitions = sum(1 for e in edges for o in e.getAllowedOutgoing(vclass) if o.getID() in ids)
print(json.dumps({"edges": len(edges), "transitions": transitions}))
