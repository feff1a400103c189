"""The map page of `routepref serve` in headless Chromium, on loopback: before any request the
page draws the network and no route; asked for a route (?route=, what two clicks ask) it lists
the routes with probabilities in the DOM and draws the learned one, whose colour (#cc00cc)
nothing else on the page has; asked for a trip so far (?trip=) it lists destination areas.
Usage: browser_check.py ROUTEPREF DRT_NET PROFILE WORKDIR"""
import os, re, shutil, signal, subprocess, sys, time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import png

rp, net, profile, work = sys.argv[1:5]
chromium = shutil.which("chromium")
if not chromium:
    sys.exit("chromium is not installed (scripts/setup.sh installs it)")
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
db = os.path.join(work, "browser.db")
env = dict(os.environ, SUMO_HOME="/usr/share/sumo")
for args in (["sample", "--net", net, "--profile", profile, "--trips", "300", "--db", db],
             ["train", "--net", net, "--model", "p", "--db", db]):
    subprocess.run([rp, *args], check=True, capture_output=True, env=env, timeout=300)

log = open(os.path.join(work, "server.log"), "w+")
server = subprocess.Popen([rp, "serve", "--db", db, "--model", "p", "--port", "0"],
                          stdout=subprocess.DEVNULL, stderr=log, env=env)
try:
    port = None
    for _ in range(600):
        log.seek(0)
        m = re.search(r"listening on http://127\.0\.0\.1:(\d+)", log.read())
        if m:
            port = int(m.group(1))
            break
        if server.poll() is not None:
            sys.exit("the server exited: " + open(log.name).read()[-2000:])
        time.sleep(0.1)
    assert port, "the server did not start"
    base = f"http://127.0.0.1:{port}/"

    def browse(query, name):
        """The DOM after the page's scripts ran, and the screenshot's pixels."""
        shot = os.path.join(work, name + ".png")
        common = [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                  "--user-data-dir=" + os.path.join(work, "profile-" + name),
                  "--window-size=900,700", "--virtual-time-budget=20000"]
        dom = subprocess.run(common + ["--dump-dom", base + query], capture_output=True,
                             text=True, timeout=120).stdout
        subprocess.run(common + ["--screenshot=" + shot, base + query], capture_output=True,
                       timeout=120)
        width, height, rows = png.decode(shot)
        assert (width, height) == (900, 700), (width, height)
        magenta = sum(1 for row in rows for px in row if px == (204, 0, 204))
        return dom, magenta, rows

    dom, magenta, rows = browse("", "before")
    assert "click two points for routes" in dom, dom[-3000:]
    assert 'class="answer"' not in dom
    assert magenta == 0, f"{magenta} route-coloured pixels before any request"
    assert len({px for row in rows[::5] for px in row[::5]}) > 5, "the network is not drawn"

    dom, magenta, _ = browse("?route=13.5200,52.4300;13.5400,52.4350", "route")
    status = re.search(r'<div id="status">([^<]*)</div>', dom)
    assert status and re.fullmatch(r"\d+ routes", status.group(1)), status and status.group(1)
    items = re.findall(r'<li class="answer">.*?</li>', dom)
    assert any("most likely: p = " in i for i in items) and any("fastest: " in i for i in items), items
    assert magenta > 300, f"only {magenta} pixels of the learned route"

    dom, _, _ = browse("?trip=13.5200,52.4300;13.5230,52.4310", "trip")
    assert re.search(r'<div id="status">\d+ destination areas</div>', dom), dom[-2000:]
    print(f"browser ok: {magenta} pixels of the learned route")
finally:
    server.send_signal(signal.SIGTERM)
    server.wait(timeout=30)
