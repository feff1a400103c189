#!/usr/bin/env bash
# A CLI test that checks the exit code and the values, not just a word in the output:
#   cli_expect.sh 'PYTHON CONDITION ON r' COMMAND [ARGS...]
# runs the command, fails unless it exits 0, reads its stdout as JSON into `r` and fails
# unless the condition holds (printing the output when it does not).
set -uo pipefail
condition=$1; shift
out=$(mktemp); trap 'rm -f "$out"' EXIT
"$@" >"$out"
rc=$?
[ $rc -eq 0 ] || { echo "exit code $rc: $*"; cat "$out"; exit 1; }
/usr/bin/python3 - "$out" "$condition" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
if not eval(sys.argv[2], {"r": r, "abs": abs, "sum": sum, "len": len, "all": all, "any": any}):
    print("condition failed:", sys.argv[2]); print(json.dumps(r)[:2000]); sys.exit(1)
print("ok")
PY
