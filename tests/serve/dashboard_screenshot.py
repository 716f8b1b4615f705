#!/usr/bin/python3
"""Takes docs/dashboard.png: `swarmgrid serve` on a database, the best cell clicked, its first
seed's snapshot strip rendered, the page captured by Debian's headless Chromium. With
`--view method` (docs/dashboard-method.png, on a method search) it waits for the method panel's
strategy table instead and captures the page as it opens.

usage: dashboard_screenshot.py --swarmgrid BUILD/swarmgrid --db FILE --out FILE.png [--view method]
"""

import argparse
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from browser_test import CHROMEDRIVER, WebDriver, free_port, wait_for  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--swarmgrid", required=True)
    ap.add_argument("--db", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--at", default="0, 300, 2400")
    ap.add_argument("--view", choices=("cell", "method"), default="cell")
    args = ap.parse_args()
    log = tempfile.NamedTemporaryFile("w+", suffix=".log", delete=False)
    serve = subprocess.Popen([args.swarmgrid, "serve", "--db", args.db, "--bind", "127.0.0.1:0"],
                             stdout=log, stderr=subprocess.STDOUT)
    dport = free_port()
    driver_proc = subprocess.Popen([CHROMEDRIVER, "--port=%d" % dport], stdout=subprocess.DEVNULL,
                                   stderr=subprocess.DEVNULL)
    driver = None
    try:
        line = wait_for("serve", lambda: open(log.name).read().strip())
        url = line.split()[2]
        wait_for("chromedriver", lambda: socket.socket().connect_ex(("127.0.0.1", dport)) == 0)
        driver = WebDriver(dport)
        driver.get(url)
        if args.view == "method":
            wait_for("the strategy table", lambda: driver.js(
                "return document.querySelectorAll('#strategy-states tbody tr').length;"))
            time.sleep(0.5)
            driver.screenshot(args.out)
            print("wrote", args.out)
            return 0
        wait_for("the heatmap", lambda: driver.js("return !!document.querySelector('#heatmap .best-mark');"))
        best = driver.js("const b = document.querySelector('#heatmap .best-mark'); return [b.dataset.ix, b.dataset.iy];")
        driver.click("#heatmap rect.cell[data-ix='%s'][data-iy='%s']" % tuple(best))
        wait_for("the cell table", lambda: driver.js("return document.querySelectorAll('#cell-jobs tbody tr').length;"))
        driver.click("#cell-jobs th[data-key=cost]")
        driver.click("#cell-jobs tbody tr")
        wait_for("the job view", lambda: driver.js("return !document.getElementById('job-view').hidden;"))
        driver.js("document.getElementById('snapshot-times').value = arguments[0];", args.at)
        driver.click("#snapshot-form button")
        wait_for("the snapshot", lambda: driver.js(
            "const i = document.getElementById('snapshot'); return !i.hidden && i.complete && i.naturalWidth;"), timeout=300)
        # Hover a cell so that the tooltip shows in the picture.
        driver.hover("#heatmap rect.cell[data-ix='%s'][data-iy='%s']" % (int(best[0]) + 5, int(best[1]) + 9))
        time.sleep(0.5)
        driver.screenshot(args.out)
        print("wrote", args.out)
        return 0
    finally:
        if driver:
            driver.quit()
        for p in (driver_proc, serve):
            p.send_signal(signal.SIGTERM)
            p.wait(timeout=10)
        os.unlink(log.name)


if __name__ == "__main__":
    sys.exit(main())
