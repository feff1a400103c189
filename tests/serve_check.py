#!/usr/bin/env python3
"""routepref serve on loopback, against the command line as its oracle. Usage:
serve_check.py ROUTEPREF NET PROFILE WORKDIR

1. Trains a model on DRT (sample 300, train), starts `serve --port 0` and reads its port.
2. 100 random queries with an answer (routes with K = 1 and 3, the fastest baseline, destinations by edges
   and by fixes) answered by the server equal the command line's answers (`route`,
   `destination`), field for field.
3. 10,001 malformed or hostile requests (bad numbers, NaN, off the map, unknown models and
   paths, huge K, too many points, a 10 MB body, truncated requests, slow clients) all get 4xx
   JSON answers; good requests interleaved with them still succeed; the server's RSS after is
   at most 1.2x before.
4. SIGTERM while clients are sending: every request sent is answered, and the server exits 0.
Every socket is on 127.0.0.1; the server is killed after 120 s whatever happens.
"""
import json, os, random, re, socket, subprocess, sys, threading, time, urllib.error, urllib.request

RP, NET, PROFILE, WORK = sys.argv[1:5]
os.makedirs(WORK, exist_ok=True)
DB = os.path.join(WORK, "serve.db")
for ext in ("", "-wal", "-shm"):
    if os.path.exists(DB + ext):
        os.remove(DB + ext)
quiet = dict(stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
subprocess.run([RP, "sample", "--net", NET, "--profile", PROFILE, "--trips", "300", "--db", DB], **quiet)
subprocess.run([RP, "train", "--net", NET, "--model", "p", "--l2", "0", "--db", DB], **quiet)

log = open(os.path.join(WORK, "serve.log"), "w")
server = subprocess.Popen([RP, "serve", "--db", DB, "--model", "p", "--port", "0",
                           "--read-timeout", "1", "--max-points", "50"],
                          stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                          errors="replace")
watchdog = threading.Timer(120, server.kill)
watchdog.start()
port = None
for line in server.stderr:
    log.write(line)
    m = re.search(r"listening on http://127\.0\.0\.1:(\d+)", line)
    if m:
        port = int(m.group(1))
        break
assert port, "the server did not start"
threading.Thread(target=lambda: [log.write(l) for l in server.stderr], daemon=True).start()
BASE = f"http://127.0.0.1:{port}"


def get(path):
    try:
        with urllib.request.urlopen(BASE + path, timeout=10) as r:
            return r.status, json.loads(r.read())
    except urllib.error.HTTPError as e:
        return e.code, json.loads(e.read())


def cli(*args):
    """The command line's answer, or None where it refuses the question (exit 1: no route)."""
    out = subprocess.run([RP, *args, "--db", DB], capture_output=True, text=True)
    if out.returncode == 1 and "routepref" in out.stderr:
        return None
    assert out.returncode == 0, (args, out.stderr)
    return json.loads(out.stdout)


def rss_kb():
    with open(f"/proc/{server.pid}/status") as f:
        return int(next(l for l in f if l.startswith("VmRSS")).split()[1])


# 2. the server's answers are the command line's
rng = random.Random(7)
edges = [f["properties"]["edges"] for f in get("/route/v1/p/13.52,52.43;13.54,52.435?alternatives=3")[1]["geojson"]["features"]]
all_edges = sorted({e for es in edges for e in es})
lon0, lon1, lat0, lat1 = 13.515, 13.545, 52.425, 52.440
same = no_route = i = 0
while same < 100 and i < 300:
    i += 1
    a = f"{rng.uniform(lon0, lon1):.5f},{rng.uniform(lat0, lat1):.5f}"
    b = f"{rng.uniform(lon0, lon1):.5f},{rng.uniform(lat0, lat1):.5f}"
    kind = i % 5
    if kind in (0, 1):
        k = 1 if kind == 0 else 3
        status, got = get(f"/route/v1/p/{a};{b}?alternatives={k}")
        want = cli("route", "--model", "p", "--from", a, "--to", b, "-k", str(k))
    elif kind == 2:
        status, got = get(f"/route/v1/fastest/{a};{b}")
        want = cli("route", "--net", NET, "--cost", "time", "--from", a, "--to", b)
    elif kind == 3:
        e = rng.sample(all_edges, 1)
        status, got = get("/destination/v1/p?edges=" + urllib.request.quote(",".join(e)) + "&k=5")
        want = cli("destination", "--model", "p", "--edges", ",".join(e), "-k", "5")
    else:  # three fixes on the fastest route between a and b, 3 m off it
        status, r = get(f"/route/v1/fastest/{a};{b}")
        line = r["geojson"]["features"][0]["geometry"]["coordinates"] if status == 200 else [
            [13.51864, 52.43130], [13.52075, 52.43408], [13.52509, 52.43140]]
        fixes = [f"{x:.5f},{y + 0.00003:.5f}" for x, y in (line[0], line[len(line) // 2], line[-1])]
        path = os.path.join(WORK, "fixes.txt")
        with open(path, "w") as f:
            f.write("\n".join(fixes) + "\n")
        status, got = get("/destination/v1/p/" + ";".join(fixes) + "?k=5")
        want = cli("destination", "--model", "p", "--trace", path, "-k", "5")
    if want is None:  # both refuse: no route between the points
        assert status == 400 and got["code"] == "NoRoute", (i, status, got)
        no_route += 1
        continue
    assert status == 200, (i, status, got)
    assert got.pop("code") == "Ok"
    assert got == want, (i, kind, a, b, json.dumps(got)[:400], json.dumps(want)[:400])
    same += 1
print(f"100 answers equal the command line's ({no_route} more draws had no route for either)")
assert same == 100, same

# 3. hostile requests
def raw(data, read=True):
    """Sends bytes on a fresh connection; the answer's first bytes (its status line), or None."""
    s = socket.create_connection(("127.0.0.1", port), timeout=10)
    try:
        s.sendall(data)
        if not read:
            return None
        got = b""
        while b"\r\n" not in got:
            c = s.recv(65536)
            if not c:
                break
            got += c
        return got
    except (BrokenPipeError, ConnectionResetError):
        return None
    finally:
        s.close()


def status_of(response):
    m = re.match(rb"HTTP/1\.1 (\d{3})", response or b"")
    return int(m.group(1)) if m else None


bad_paths = [
    "/route/v1/p/abc,def;1,2", "/route/v1/p/nan,nan;1,2", "/route/v1/p/1e999,1;2,3",
    "/route/v1/p/13.52,52.43", "/route/v1/p/13.52,52.43;13.53,52.44;13.54,52.45",
    "/route/v1/p/0,0;1,1", "/route/v1/p/200,95;1,1", "/route/v1/nosuch/13.52,52.43;13.53,52.44",
    "/route/v1/p/13.52,52.43;13.53,52.44?alternatives=100000",
    "/route/v1/p/13.52,52.43;13.53,52.44?alternatives=-1",
    "/route/v1/p/13.52,52.43;13.53,52.44?alternatives=3x",
    "/route/v1/p/13.52,52.43;13.53,52.44?geometries=polyline",
    "/route/v1/fastest/13.52,52.43;13.53,52.44?alternatives=2",
    "/destination/v1/p", "/destination/v1/p?edges=nosuch", "/destination/v1/p/0,0;0.1,0.1",
    "/destination/v1/p/" + ";".join(["13.52,52.43"] * 60), "/destination/v1/p?k=0&edges=x",
    "/nearest/v1/1,2,3", "/nearest/v1/13.52,52.43;13.52,52.43", "/no/such/endpoint", "/route",
    "/route/v1/p/" + "9" * 5000 + ",1;1,1",
    # bytes that are not UTF-8 where the server echoes what it got (an edge id, a model name,
    # a coordinate): the answer must still be JSON
    "/destination/v1/p?edges=%FF%FE", "/route/v1/%FFp/13.52,52.43;13.53,52.44",
    "/route/v1/p/%FF1,1;1,1", "/network/v1/%C3%28",
]
good = "/route/v1/p/13.5200,52.4300;13.5400,52.4350"
# warm-up on 16 connections at once, so that every worker thread has its allocator arena
# before the baseline is read
def warm_up():
    for path in bad_paths + [good] * 5:
        get(urllib.request.quote(path, safe="/;,?=&%"))
warm = [threading.Thread(target=warm_up) for _ in range(16)]
for t in warm:
    t.start()
for t in warm:
    t.join()
before = rss_kb()
codes = {}
n_bad = n_good = 0
for i in range(11112):  # 10,001 hostile requests, 1,111 good ones among them
    kind = i % 10
    if kind < 7:
        path = bad_paths[rng.randrange(len(bad_paths))]
        status, body = get(urllib.request.quote(path, safe="/;,?=&%"))
        assert 400 <= status < 500 and "code" in body and "message" in body, (path, status, body)
    elif kind == 7:   # truncated request: half a request line, then the client is done
        s = socket.create_connection(("127.0.0.1", port), timeout=10)
        s.sendall(b"GET /route/v1/p/13.52,52.43;13")
        s.shutdown(socket.SHUT_WR)
        while s.recv(4096):
            pass  # until the server closes its side
        s.close()
        status = "truncated"
    elif kind == 8:   # garbage that is no HTTP
        status = status_of(raw(bytes(rng.randrange(256) for _ in range(200)) + b"\r\n\r\n"))
        assert status is None or 400 <= status < 500, status
    else:
        status, body = get(good)
        assert status == 200 and body["routes"], body
        n_good += 1
    codes[status] = codes.get(status, 0) + 1
    n_bad += kind != 9
# a 10 MB body, and slow clients that stop half-way (dropped after the 1 s read timeout)
big = b"POST /route/v1/p/13.52,52.43;13.53,52.44 HTTP/1.1\r\nHost: x\r\nContent-Length: 10485760\r\n\r\n"
s = socket.create_connection(("127.0.0.1", port), timeout=10)
try:
    s.sendall(big + b"x" * 10485760)
except (BrokenPipeError, ConnectionResetError):
    pass  # the server answered and closed before reading the body
try:
    status = status_of(s.recv(65536))
except ConnectionResetError:
    status = None
s.close()
assert status == 413, status
slow = [threading.Thread(target=raw, args=(b"GET /health HTTP/1.1\r\nHost: x\r\n",))
        for _ in range(3)]  # the headers never end: dropped after the read timeout
for t in slow:
    t.start()
time.sleep(0.2)
assert get(good)[0] == 200  # answered while the slow clients hang
for t in slow:
    t.join(timeout=15)
after = rss_kb()
print(f"{n_bad} hostile requests answered 4xx (statuses {sorted(codes.items(), key=str)}), "
      f"{n_good} good ones interleaved answered 200; RSS {before} -> {after} kB")
assert after <= 1.2 * before, (before, after)

# 4. SIGTERM while clients send: every request sent is answered
answers, errors = [], []
def client():
    for _ in range(5):
        try:
            answers.append(get(good)[0])
        except urllib.error.URLError as e:  # refused after the listener closed: never sent
            if not isinstance(e.reason, ConnectionRefusedError):
                errors.append(repr(e))
threads = [threading.Thread(target=client) for _ in range(16)]
for t in threads:
    t.start()
while len(answers) < 10:
    time.sleep(0.005)
server.send_signal(15)
for t in threads:
    t.join()
code = server.wait(timeout=30)
watchdog.cancel()
assert not errors, errors
assert all(a == 200 for a in answers), answers
assert code == 0, code
print(f"SIGTERM: {len(answers)} requests answered, none lost, exit {code}")
print("serve ok")
