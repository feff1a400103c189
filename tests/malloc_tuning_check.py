#!/usr/bin/env python3
"""routepref starts itself again once with glibc's 2 MB pages (tools::tune_malloc). Usage:
malloc_tuning_check.py ROUTEPREF NET PROFILE WORKDIR

Trains a model on NET (sample 100, train), then starts `serve --port 0` under three
environments and reads the running server's environment from the kernel (/proc/PID/environ,
the oracle): GLIBC_TUNABLES unset gives glibc.malloc.hugetlb=1; another tunable is kept and
hugetlb added after it; a hugetlb the user set is left as it is. The process is the one
started (the same PID: exec, not a child). Every server is killed after 30 s whatever happens.
"""
import os, re, subprocess, sys, threading

RP, NET, PROFILE, WORK = sys.argv[1:5]
os.makedirs(WORK, exist_ok=True)
DB = os.path.join(WORK, "tuning.db")
for ext in ("", "-wal", "-shm"):
    if os.path.exists(DB + ext):
        os.remove(DB + ext)
quiet = dict(stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
subprocess.run([RP, "sample", "--net", NET, "--profile", PROFILE, "--trips", "100", "--db", DB], **quiet)
subprocess.run([RP, "train", "--net", NET, "--model", "p", "--l2", "0", "--db", DB], **quiet)


def tunables_of_server(tunables):
    env = {k: v for k, v in os.environ.items() if k != "GLIBC_TUNABLES"}
    if tunables is not None:
        env["GLIBC_TUNABLES"] = tunables
    server = subprocess.Popen([RP, "serve", "--db", DB, "--model", "p", "--port", "0"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                              errors="replace", env=env)
    watchdog = threading.Timer(30, server.kill)
    watchdog.start()
    try:
        for line in server.stderr:
            if re.search(r"listening on http://127\.0\.0\.1:\d+", line):
                break
        else:
            raise AssertionError(f"the server did not start (GLIBC_TUNABLES={tunables})")
        # glibc parses GLIBC_TUNABLES in place, each ':' turned into the NUL that ends an
        # entry here: the entries after it that name a tunable are its own
        with open(f"/proc/{server.pid}/environ", "rb") as f:
            entries = f.read().decode(errors="replace").split("\0")
        values = []
        for e in entries:
            if e.startswith("GLIBC_TUNABLES="):
                values.append(e[len("GLIBC_TUNABLES="):])
            elif values and e.startswith("glibc.") and "=" in e:
                values[-1] += ":" + e
        with open(f"/proc/{server.pid}/cmdline", "rb") as f:
            assert f.read().split(b"\0")[1] == b"serve", "the PID runs another program"
    finally:
        server.terminate()
        server.wait()
        watchdog.cancel()
    assert len(values) == 1, values
    return values[0]


for given, want in ((None, "glibc.malloc.hugetlb=1"),
                    ("glibc.malloc.check=0", "glibc.malloc.check=0:glibc.malloc.hugetlb=1"),
                    ("glibc.malloc.hugetlb=0", "glibc.malloc.hugetlb=0")):
    got = tunables_of_server(given)
    assert got == want, f"GLIBC_TUNABLES={given}: the server runs with {got}, want {want}"
print("malloc tuning ok")
