#!/usr/bin/python3
"""The dashboard as a person sees it: a live search, `swarmgrid serve`, and Debian's headless
Chromium driven through chromedriver (the W3C WebDriver protocol, spoken with urllib only).

It starts a coordinator on a small spec, serves its database, opens the page before any worker
runs, starts a worker, and requires the heatmap to fill in while results land (without a
reload). Then it reads the numbers out of the DOM and requires them to equal
`swarmgrid query cells`, pins the third axis to its other value and checks again, clicks a cell
and checks its table against `swarmgrid query jobs`, sorts it, opens a job's series and
snapshot, checks the provenance shows the endpoint the coordinator bound, and saves a screenshot
(OUT/dashboard.png) as the test's artifact. Last, a small CMA-ES search is run and served: its
method panel must list every stored strategy step with the numbers of /api/db/0/strategy and
mark the strategy's answer among its candidates
(OUT/dashboard-method.png).

usage: browser_test.py --swarmgrid BUILD/swarmgrid --out DIR
"""

import argparse
import base64
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request

ELEMENT = "element-6066-11e4-a52e-4f735466cecf"
CHROMIUM = "/usr/bin/chromium"
CHROMEDRIVER = "/usr/bin/chromedriver"

SPEC = {
    "name": "browser-test",
    "description": "5 x 5 wheel speeds x 2 arenas, 2 seeds, 2 x 8 robots, 1200 s",
    "scenario": {"groups": 2, "robots_per_group": 8, "duration": 1200.0},
    "axes": [
        {"field": "controller.vl2", "values": [-1.0, -0.5, 0.0, 0.5, 1.0]},
        {"field": "controller.vr2", "values": [-1.0, -0.5, 0.0, 0.5, 1.0]},
        {"field": "arena", "values": [100.0, 140.0]},
    ],
    "seeds": 2,
    "series_every": 30.0,
}
CELLS_PER_SLICE = 25

# A CMA-ES search small enough to run in seconds, long enough to reach its final race.
METHOD_SPEC = {
    "name": "browser-method-test",
    "scenario": {"groups": 2, "robots_per_group": 3, "arena": 100.0, "duration": 5.0},
    "space": [
        {"field": "controller.vl2", "min": -1, "max": 1},
        {"field": "controller.vr2", "min": -1, "max": 1},
    ],
    "method": {"name": "cmaes", "budget": 400},
    "seeds": {"first": 1, "count": 1000},
}


class Failure(Exception):
    pass


def check(condition, message):
    if not condition:
        raise Failure(message)


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for(what, condition, timeout=60.0, every=0.2):
    end = time.time() + timeout
    while time.time() < end:
        value = condition()
        if value:
            return value
        time.sleep(every)
    raise Failure("timed out waiting for " + what)


class WebDriver:
    def __init__(self, port):
        self.base = "http://127.0.0.1:%d" % port
        caps = {
            "capabilities": {
                "alwaysMatch": {
                    "browserName": "chrome",
                    "goog:chromeOptions": {
                        "binary": CHROMIUM,
                        "args": ["--headless=new", "--no-sandbox", "--disable-gpu",
                                 "--disable-dev-shm-usage", "--window-size=1400,1500",
                                 "--hide-scrollbars", "--force-device-scale-factor=1"],
                    },
                }
            }
        }
        self.session = self.call("POST", "/session", caps)["sessionId"]

    def call(self, method, path, body=None):
        data = json.dumps(body if body is not None else {}).encode() if method == "POST" else None
        req = urllib.request.Request(self.base + path, data=data, method=method,
                                     headers={"Content-Type": "application/json"})
        try:
            with urllib.request.urlopen(req, timeout=120) as res:
                return json.loads(res.read())["value"]
        except urllib.error.HTTPError as e:
            raise Failure("webdriver %s %s: %s" % (method, path, e.read()[:400]))

    def s(self, path):
        return "/session/" + self.session + path

    def get(self, url):
        self.call("POST", self.s("/url"), {"url": url})

    def js(self, script, *args):
        return self.call("POST", self.s("/execute/sync"), {"script": script, "args": list(args)})

    def find(self, css):
        return self.call("POST", self.s("/element"), {"using": "css selector", "value": css})[ELEMENT]

    def click(self, css):
        self.call("POST", self.s("/element/%s/click" % self.find(css)), {})

    def hover(self, css):
        el = self.find(css)
        self.call("POST", self.s("/actions"), {"actions": [{
            "type": "pointer", "id": "mouse", "parameters": {"pointerType": "mouse"},
            "actions": [{"type": "pointerMove", "duration": 0, "origin": {ELEMENT: el}, "x": 0, "y": 0}]}]})

    def screenshot(self, path):
        with open(path, "wb") as f:
            f.write(base64.b64decode(self.call("GET", self.s("/screenshot"))))

    def quit(self):
        try:
            self.call("DELETE", self.s(""))
        except Exception:
            pass


def dom_cells(driver):
    """Every filled heatmap cell as the page holds it: exact numbers from its data attributes."""
    return driver.js("""
        return [...document.querySelectorAll('#heatmap rect.cell.filled')].map((r) => ({
          x: Number(r.dataset.x), y: Number(r.dataset.y), n: Number(r.dataset.n),
          mean: Number(r.dataset.mean), sem: r.dataset.sem === '' ? null : Number(r.dataset.sem)}));""")


def compare_cells(driver, cells, arena):
    want = {(r["vl2"], r["vr2"]): r for r in cells if r["arena"] == arena}
    check(len(want) == CELLS_PER_SLICE, "query cells has %d cells at arena %s" % (len(want), arena))
    got = dom_cells(driver)
    check(len(got) == CELLS_PER_SLICE,
          "the page shows %d filled cells at arena %s, expected %d" % (len(got), arena, CELLS_PER_SLICE))
    for c in got:
        row = want.get((c["x"], c["y"]))
        check(row is not None, "the page shows a cell %s that query cells lacks" % c)
        for key, dom in (("n", c["n"]), ("mean_cost", c["mean"]), ("sem_cost", c["sem"])):
            check(dom == row[key], "cell (%s, %s) arena %s: page %s = %r, query cells %r"
                  % (c["x"], c["y"], arena, key, dom, row[key]))


def serve_url(start, tmp, db, log):
    """Starts `serve` on `db` and returns its address once it has printed it."""
    start(["serve", "--db", db, "--bind", "127.0.0.1:0"], log)
    line = wait_for("serve to print its address", lambda: open(os.path.join(tmp, log)).read().strip())
    check("http://127.0.0.1:" in line, "serve printed: " + line)
    return line.split()[2]


def close(a, b):
    """The page prints 3 or 4 significant digits: equal to that precision."""
    return abs(a - b) <= 5e-3 * max(abs(a), abs(b), 1e-300)


def check_candidates_table(driver, url):
    """The candidates table marks the strategy's answer, the row `query best` flags."""
    with urllib.request.urlopen(url + "api/db/0/best") as r:
        answers = [row["candidate"] for row in json.load(r) if row["strategy_best"]]
    check(len(answers) == 1, "the API names %d answers" % len(answers))
    wait_for("the candidates table", lambda: driver.js(
        "return document.querySelectorAll('#candidates tbody tr').length;"))
    marked = driver.js("return [...document.querySelectorAll('#candidates tbody tr.answer')].map((r) => Number(r.dataset.candidate));")
    check(marked == answers, "the candidates table marks %s as the answer, the API %s" % (marked, answers))
    check(("answer #%d" % answers[0]) in driver.js("return document.getElementById('method-note').textContent;"),
          "the method note does not name the answer #%d" % answers[0])


def check_strategy_panel(driver, url):
    """The method panel's strategy table, newest step first, against the API's numbers."""
    with urllib.request.urlopen(url + "api/db/0/strategy?limit=50") as r:
        page = json.load(r)
    check(page["method"] == "cmaes" and page["total"] == len(page["steps"]) > 3,
          "the CMA-ES search stored %s steps" % page["total"])
    wait_for("the strategy table", lambda: driver.js(
        "return document.querySelectorAll('#strategy-states tbody tr').length;") == page["total"])
    rows = driver.js("""return [...document.querySelectorAll('#strategy-states tbody tr')].map((r) =>
        ({step: Number(r.dataset.step), cells: [...r.cells].map((c) => c.textContent)}));""")
    heads = driver.js("return [...document.querySelectorAll('#strategy-states thead th')].map((h) => h.textContent);")
    for name in ("step", "σ", "mean", "sd", "cov. diagonal", "eigenvalues", "survivors"):
        check(name in heads, "the strategy table has no %r column: %s" % (name, heads))
    col = {h: i for i, h in enumerate(heads)}
    check([r["step"] for r in rows] == [s["step"] for s in reversed(page["steps"])],
          "the strategy table's steps %s are not the stored ones, newest first" % [r["step"] for r in rows])
    final_race = False
    for row, step in zip(rows, reversed(page["steps"])):
        st = step["state"]
        cells = row["cells"]
        check(close(float(cells[col["σ"]]), st["sigma"]), "step %d: σ %s, API %r" % (step["step"], cells[col["σ"]], st["sigma"]))
        for name, key in (("mean", "mean"), ("sd", "sd"), ("cov. diagonal", "covariance_diagonal"),
                          ("eigenvalues", "eigenvalues")):
            shown = [float(x) for x in cells[col[name]].split(", ")]
            check(len(shown) == len(st[key]) and all(close(a, b) for a, b in zip(shown, st[key])),
                  "step %d: %s %s, API %r" % (step["step"], name, cells[col[name]], st[key]))
        if st["race"]:
            final_race = True
            check(cells[col["survivors"]].startswith("%d of %d" % (st["race"]["alive"], st["race"]["candidates"])),
                  "step %d: survivors %r, API %r" % (step["step"], cells[col["survivors"]], st["race"]))
    check(final_race, "no step of the final race was shown")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--swarmgrid", required=True)
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    for tool in (CHROMIUM, CHROMEDRIVER):
        check(os.access(tool, os.X_OK), tool + " is missing: deploy/setup.sh installs chromium and chromium-driver")
    os.makedirs(args.out, exist_ok=True)
    exe = os.path.abspath(args.swarmgrid)
    tmp = tempfile.mkdtemp(prefix="swarmgrid-browser-")
    procs = []
    driver = None

    def start(cmd, log):
        p = subprocess.Popen(cmd, stdout=open(os.path.join(tmp, log), "w"), stderr=subprocess.STDOUT)
        procs.append(p)
        return p

    def swarmgrid(*a):
        return subprocess.run([exe, *a], capture_output=True, text=True, timeout=120)

    try:
        spec = os.path.join(tmp, "spec.json")
        db = os.path.join(tmp, "search.db")
        with open(spec, "w") as f:
            json.dump(SPEC, f)
        endpoint = "tcp://127.0.0.1:%d" % free_port()
        start([exe, "coordinator", "--spec", spec, "--db", db, "--bind", endpoint, "--progress", "none"],
              "coordinator.log")
        wait_for("the coordinator to create its database",
                 lambda: os.path.exists(db) and swarmgrid("status", "--db", db).returncode == 0)

        serve = start([exe, "serve", "--db", db, "--bind", "127.0.0.1:0"], "serve.log")
        line = wait_for("serve to print its address",
                        lambda: open(os.path.join(tmp, "serve.log")).read().strip())
        check("http://127.0.0.1:" in line, "serve printed: " + line)
        url = line.split()[2]

        dport = free_port()
        start([CHROMEDRIVER, "--port=%d" % dport], "chromedriver.log")
        wait_for("chromedriver", lambda: socket.socket().connect_ex(("127.0.0.1", dport)) == 0)
        driver = WebDriver(dport)
        driver.get(url)
        driver.js("window.__sameDocument = 'yes';")

        # Before any worker: the page is up, the grid drawn and empty.
        wait_for("the empty heatmap", lambda: driver.js(
            "const f = document.getElementById('cells-filled'); return f && f.dataset.filled === '0';"))
        check(driver.js("return document.querySelectorAll('#heatmap rect.cell').length;") == CELLS_PER_SLICE,
              "the heatmap does not draw 5 x 5 cells")
        check(driver.js("return document.querySelector('#heatmap-controls select[aria-label=arena]').value;") == "100",
              "the third axis (arena) is not pinned to its first value")

        start([exe, "worker", "--connect", endpoint, "--threads", "1", "--name", "browser-worker"], "worker.log")
        seen = []

        def finished():
            n = int(driver.js("return document.getElementById('cells-filled').dataset.filled;"))
            if not seen or seen[-1] != n:
                seen.append(n)
            pill = driver.js("return document.getElementById('state-pill').textContent;")
            return n == CELLS_PER_SLICE and pill == "finished"

        wait_for("the heatmap to fill in and the search to finish", finished, timeout=240, every=0.25)
        check(driver.js("return window.__sameDocument;") == "yes", "the page reloaded instead of updating")
        check(seen == sorted(seen), "filled cells went down: %s" % seen)
        check(any(0 < n < CELLS_PER_SLICE for n in seen),
              "never saw a partly filled heatmap while results landed: %s" % seen)
        print("filled cells seen while the search ran:", seen)

        q = swarmgrid("query", "cells", "--db", db, "--format", "json")
        check(q.returncode == 0, "query cells failed: " + q.stderr)
        cells = json.loads(q.stdout)
        compare_cells(driver, cells, 100.0)
        check(driver.js("return document.querySelector('[data-tile=done] .tile-value').textContent;") == "100",
              "the Done tile does not say 100")
        check(driver.js("return document.querySelectorAll('#workers tbody tr').length;") == 1,
              "the workers table does not list the one worker")

        # Hover: the tooltip says the cell's n and mean.
        best = driver.js("const b = document.querySelector('#heatmap .best-mark'); return [b.dataset.ix, b.dataset.iy];")
        check(best is not None, "no best cell marked")
        cell_css = "#heatmap rect.cell[data-ix='%s'][data-iy='%s']" % tuple(best)
        driver.hover(cell_css)
        tip = wait_for("the tooltip", lambda: driver.js(
            "const t = document.getElementById('tooltip'); return t.hidden ? '' : t.innerText;"))
        want_best = min((r for r in cells if r["arena"] == 100.0), key=lambda r: r["mean_cost"])
        check("n\t%d" % want_best["n"] in tip or "n %d" % want_best["n"] in tip, "tooltip lacks n: %r" % tip)
        check("mean cost" in tip and "sem" in tip, "tooltip lacks mean and sem: %r" % tip)
        bx = driver.js("return Number(document.querySelector(arguments[0]).dataset.x);", cell_css)
        by = driver.js("return Number(document.querySelector(arguments[0]).dataset.y);", cell_css)
        check((bx, by) == (want_best["vl2"], want_best["vr2"]),
              "best cell marked at (%s, %s), query cells says (%s, %s)" % (bx, by, want_best["vl2"], want_best["vr2"]))
        check(driver.js("return !!document.querySelector('#heatmap line.diagonal');"), "no vl2 = vr2 diagonal")

        # The same cell view, then the other arena.
        driver.click(cell_css)
        wait_for("the cell's table", lambda: driver.js(
            "return document.querySelectorAll('#cell-jobs tbody tr').length;") == 2)
        jq = swarmgrid("query", "jobs", "--db", db, "--format", "json")
        check(jq.returncode == 0, "query jobs failed: " + jq.stderr)
        jobs = [j for j in json.loads(jq.stdout)
                if (j["vl2"], j["vr2"], j["arena"]) == (want_best["vl2"], want_best["vr2"], 100.0)]
        rows = driver.js("""return [...document.querySelectorAll('#cell-jobs tbody tr')].map((r) =>
            ({id: Number(r.dataset.job), cost: Number(r.dataset.cost), seed: Number(r.cells[0].textContent)}));""")
        check(sorted((r["id"], r["seed"], r["cost"]) for r in rows) ==
              sorted((j["id"], j["seed"], j["cost"]) for j in jobs),
              "the cell's table %s differs from query jobs %s" % (rows, jobs))
        chip = driver.js("return Number(document.querySelector('#cell-stats [data-stat=\"mean cost\"]').dataset.value);")
        check(chip == want_best["mean_cost"], "the cell's mean %r differs from query cells %r" % (chip, want_best["mean_cost"]))
        # Sorting by cost, both ways.
        driver.click("#cell-jobs th[data-key=cost]")
        up = driver.js("return [...document.querySelectorAll('#cell-jobs tbody tr')].map((r) => Number(r.dataset.cost));")
        driver.click("#cell-jobs th[data-key=cost]")
        down = driver.js("return [...document.querySelectorAll('#cell-jobs tbody tr')].map((r) => Number(r.dataset.cost));")
        check(up == sorted(up) and down == sorted(down, reverse=True) and up != down,
              "sorting by cost does not order the table: %s then %s" % (up, down))

        # A job: its series (pc, u, d) and a snapshot strip drawn on request.
        driver.click("#cell-jobs tbody tr")
        wait_for("the job's series", lambda: driver.js("return document.querySelectorAll('#series svg.chart').length;") == 3)
        driver.js("document.getElementById('snapshot-times').value = '0, 600, 1200';")
        driver.click("#snapshot-form button")
        wait_for("the snapshot strip", lambda: driver.js(
            "const i = document.getElementById('snapshot'); return !i.hidden && i.complete && i.naturalWidth;"), timeout=120)
        width = driver.js("return document.getElementById('snapshot').naturalWidth;")
        check(width == 3 * 200, "the snapshot strip is %s px wide, expected 3 panels of 200" % width)

        # The other value of the pinned axis.
        driver.js("""const s = document.querySelector('#heatmap-controls select[aria-label=arena]');
                     s.value = '140'; s.dispatchEvent(new Event('change'));""")
        wait_for("the arena = 140 slice", lambda: driver.js(
            "return document.getElementById('heatmap-title').textContent.includes('arena = 140');"))
        compare_cells(driver, cells, 140.0)
        driver.js("""const s = document.querySelector('#heatmap-controls select[aria-label=arena]');
                     s.value = '100'; s.dispatchEvent(new Event('change'));""")
        wait_for("the arena = 100 slice again", lambda: driver.js(
            "return document.getElementById('heatmap-title').textContent.includes('arena = 100');"))
        time.sleep(0.5)
        shot = os.path.join(args.out, "dashboard.png")
        driver.screenshot(shot)
        print("screenshot:", shot)
        check(serve.poll() is None, "serve exited during the test")
        # The provenance names the endpoint the coordinator bound.
        endpoints = driver.js("return [...document.querySelectorAll('#provenance tbody tr')].map((r) => r.cells[7].textContent);")
        check(endpoints == [endpoint], "the provenance shows endpoints %s, the coordinator bound %s" % (endpoints, endpoint))

        # A method search: the strategy's state per generation.
        method_spec = os.path.join(tmp, "method.json")
        method_db = os.path.join(tmp, "method.db")
        with open(method_spec, "w") as f:
            json.dump(METHOD_SPEC, f)
        run = swarmgrid("run", "--spec", method_spec, "--db", method_db, "--threads", "1", "--progress", "none")
        check(run.returncode == 0, "the method search failed: " + run.stderr)
        method_url = serve_url(lambda cmd, log: start([exe, *cmd], log), tmp, method_db, "serve-method.log")
        driver.get(method_url)
        check_strategy_panel(driver, method_url)
        check_candidates_table(driver, method_url)
        time.sleep(0.3)
        shot = os.path.join(args.out, "dashboard-method.png")
        driver.screenshot(shot)
        print("screenshot:", shot)
        print("browser test passed")
        return 0
    except Failure as e:
        if driver:
            try:
                driver.screenshot(os.path.join(args.out, "dashboard-failure.png"))
            except Exception:
                pass
        for name in ("coordinator.log", "serve.log", "worker.log"):
            p = os.path.join(tmp, name)
            if os.path.exists(p):
                print("--- " + name + ":\n" + open(p).read()[-2000:])
        print("FAILED: " + str(e))
        return 1
    finally:
        if driver:
            driver.quit()
        for p in reversed(procs):
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
                try:
                    p.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
