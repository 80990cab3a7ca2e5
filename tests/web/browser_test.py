#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The retrieval web interface in a real browser.

Generates a few stars with the salient program, indexes them, starts
`salient serve --port 0`, loads /?id=..&strategy=relation&top=5 in headless
Chromium (--dump-dom) and checks the DOM: the thumbnail view lists the
expected models in rank order with their scores, and the model view shows
the query model's parts table. Then it uploads a mesh through the API and
loads the page's link to that upload (/?upload=KEY): the page ranks the
models as the upload's answer did. Last it drives the model view through
the DevTools protocol (over a pipe): a right-button and a shift drag pan it
by the pointer's motion and move the drawing as much, a left drag turns
it, the wheel zooms it and a double click puts it back. The server is
stopped whatever happens.

usage: browser_test.py --salient PATH --chromium PATH
"""
import argparse
import html.parser
import json
import math
import os
import select
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import urllib.request

TIMEOUT_S = 300


class Dom(html.parser.HTMLParser):
    """Collects the result cards, the parts rows and a few texts."""

    def __init__(self):
        super().__init__()
        self.results = []      # dicts: rank, id, score, texts
        self.part_rows = 0
        self.body_state = None
        self.model_title = ""
        self.strategies = []   # (value, text) of the strategy choice
        self._option = None
        self._in_strategy = False
        self._card = None
        self._span = None
        self._in_title = False

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        classes = (a.get("class") or "").split()
        if tag == "body":
            self.body_state = a.get("data-state")
        if tag == "li" and "result" in classes:
            self._card = {"rank": a.get("data-rank"), "id": a.get("data-id"),
                          "score": a.get("data-score"), "spans": {}}
            self.results.append(self._card)
        if tag == "span" and self._card is not None and classes:
            self._span = classes[0]
            self._card["spans"][self._span] = ""
        if tag == "tr" and "part" in classes:
            self.part_rows += 1
        if tag == "h2" and a.get("id") == "model-title":
            self._in_title = True
        if tag == "select":
            self._in_strategy = a.get("id") == "strategy"
        if tag == "option" and self._in_strategy:
            self._option = [a.get("value"), ""]
            self.strategies.append(self._option)

    def handle_endtag(self, tag):
        if tag == "span":
            self._span = None
        if tag == "li":
            self._card = None
        if tag == "h2":
            self._in_title = False
        if tag == "option":
            self._option = None
        if tag == "select":
            self._in_strategy = False

    def handle_data(self, data):
        if self._card is not None and self._span:
            self._card["spans"][self._span] += data
        if self._in_title:
            self.model_title += data
        if self._option is not None:
            self._option[1] += data


def fail(message):
    print("FAIL: " + message, file=sys.stderr)
    sys.exit(1)


def run(cmd, **kw):
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=TIMEOUT_S, **kw)
    if r.returncode != 0:
        fail("%s: exit %d\n%s%s" % (" ".join(cmd), r.returncode, r.stdout, r.stderr))
    return r.stdout


class DevTools:
    """Chromium driven through the DevTools protocol over a pipe
    (--remote-debugging-pipe: the browser reads JSON commands, each ended by
    a NUL byte, on its fd 3 and writes the answers and events on fd 4), so
    that the test needs no package beyond Python and Chromium."""

    def __init__(self, chromium, profile):
        to_browser_r, self._to_browser = os.pipe()
        self._from_browser, from_browser_w = os.pipe()

        def wire():
            # the browser's fds 3 and 4, whatever numbers the pipes have
            high_r, high_w = os.dup(to_browser_r), os.dup(from_browser_w)
            os.dup2(high_r, 3)
            os.dup2(high_w, 4)

        self._proc = subprocess.Popen(
            [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
             "--disable-extensions", "--user-data-dir=" + profile,
             "--window-size=1200,1600", "--remote-debugging-pipe"],
            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
            close_fds=False, preexec_fn=wire)
        os.close(to_browser_r)
        os.close(from_browser_w)
        self._buffer = b""
        self._next_id = 0
        self.session = None

    def call(self, method, params=None, session=True, tolerate=False):
        """Sends one command and returns its result (events are dropped); an
        error fails the test, or gives None with `tolerate`."""
        self._next_id += 1
        message = {"id": self._next_id, "method": method, "params": params or {}}
        if session and self.session:
            message["sessionId"] = self.session
        os.write(self._to_browser, json.dumps(message).encode() + b"\0")
        deadline = time.monotonic() + 60
        while True:
            while b"\0" in self._buffer:
                raw, self._buffer = self._buffer.split(b"\0", 1)
                answer = json.loads(raw)
                if answer.get("id") == self._next_id:
                    if "error" in answer:
                        if tolerate:
                            return None
                        fail("DevTools %s: %s" % (method, answer["error"]))
                    return answer.get("result", {})
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([self._from_browser], [], [], left)[0]:
                fail("DevTools %s: no answer in 60 s" % method)
            chunk = os.read(self._from_browser, 1 << 16)
            if not chunk:
                fail("DevTools %s: the browser closed the pipe" % method)
            self._buffer += chunk

    def open(self, url):
        target = self.call("Target.createTarget", {"url": url}, session=False)["targetId"]
        self.session = self.call("Target.attachToTarget",
                                 {"targetId": target, "flatten": True},
                                 session=False)["sessionId"]

    def eval(self, expression, tolerate=False):
        """The value of `expression` in the page; an exception fails the
        test, or gives None with `tolerate` (a page still loading)."""
        r = self.call("Runtime.evaluate", {"expression": expression, "returnByValue": True,
                                           "awaitPromise": True}, tolerate=tolerate)
        if r is None or "exceptionDetails" in r:
            if tolerate:
                return None
            fail("page: %s raised %s" % (expression, r["exceptionDetails"]))
        return r["result"].get("value")

    def wait_for(self, expression, what, deadline):
        """Polls until `expression` is true in the page (errors while the
        page loads count as false)."""
        while self.eval(expression, tolerate=True) is not True:
            if time.monotonic() > deadline:
                fail("model view: %s never happened" % what)
            time.sleep(0.1)

    def mouse(self, kind, x, y, button="none", buttons=0, modifiers=0, clicks=1, **extra):
        params = {"type": kind, "x": x, "y": y, "button": button, "buttons": buttons,
                  "modifiers": modifiers, "clickCount": clicks}
        params.update(extra)
        self.call("Input.dispatchMouseEvent", params)

    def drag(self, x, y, dx, dy, button, modifiers=0):
        mask = {"left": 1, "right": 2, "middle": 4}[button]
        self.mouse("mousePressed", x, y, button, mask, modifiers)
        self.mouse("mouseMoved", x + dx / 2, y + dy / 2, button, mask, modifiers)
        self.mouse("mouseMoved", x + dx, y + dy, button, mask, modifiers)
        self.mouse("mouseReleased", x + dx, y + dy, button, 0, modifiers)

    def close(self):
        try:
            self.call("Browser.close", session=False)
            self._proc.wait(timeout=30)
        except (subprocess.TimeoutExpired, SystemExit):
            self._proc.kill()
            self._proc.wait()
        finally:
            os.close(self._to_browser)
            os.close(self._from_browser)


# The view state and the painted pixels' centroid and extent on the model
# canvas, from the page itself.
VIEW_JS = "JSON.stringify({yaw: view.yaw, pitch: view.pitch, zoom: view.zoom, " \
          "panX: view.panX, panY: view.panY})"
PIXELS_JS = """(() => {
  const c = document.getElementById('model-canvas');
  const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
  let n = 0, sx = 0, sy = 0, x0 = c.width, x1 = -1, y0 = c.height, y1 = -1;
  for (let y = 0; y < c.height; ++y)
    for (let x = 0; x < c.width; ++x)
      if (d[4 * (y * c.width + x) + 3] > 0) {
        ++n; sx += x; sy += y;
        x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y);
      }
  return JSON.stringify({n: n, cx: sx / Math.max(n, 1), cy: sy / Math.max(n, 1),
                         w: x1 - x0, h: y1 - y0});
})()"""


def check_model_view(chromium, profile, url):
    """Drags, wheels and double-clicks the model view through DevTools and
    checks the view state and where the model is drawn."""
    tools = DevTools(chromium, profile)
    try:
        tools.open(url)
        deadline = time.monotonic() + TIMEOUT_S
        tools.wait_for("document.body !== null && document.body.dataset.state === 'ready'",
                       "the page getting ready", deadline)
        tools.wait_for("view.mesh !== null", "drawing the mesh", deadline)
        rect = json.loads(tools.eval(
            "(() => { const c = document.getElementById('model-canvas'); c.scrollIntoView();"
            " const r = c.getBoundingClientRect();"
            " return JSON.stringify({x: r.left + r.width / 2, y: r.top + r.height / 2,"
            " k: c.width / c.clientWidth}); })()"))
        x, y, k = rect["x"], rect["y"], rect["k"]
        view0 = json.loads(tools.eval(VIEW_JS))
        pixels0 = json.loads(tools.eval(PIXELS_JS))
        if pixels0["n"] < 500:
            fail("model view: only %d pixels drawn" % pixels0["n"])

        # a right-button drag pans by the pointer's motion in canvas pixels,
        # and the drawing moves with it
        tools.drag(x, y, 40, 24, "right")
        view = json.loads(tools.eval(VIEW_JS))
        if abs(view["panX"] - 40 * k) > 1e-6 or abs(view["panY"] - 24 * k) > 1e-6:
            fail("right drag by (40, 24): pan %s, expected (%g, %g)"
                 % ((view["panX"], view["panY"]), 40 * k, 24 * k))
        if (view["yaw"], view["pitch"], view["zoom"]) != (view0["yaw"], view0["pitch"], view0["zoom"]):
            fail("right drag turned or zoomed the model: %s" % view)
        pixels = json.loads(tools.eval(PIXELS_JS))
        if abs(pixels["cx"] - pixels0["cx"] - 40 * k) > 0.5 or \
                abs(pixels["cy"] - pixels0["cy"] - 24 * k) > 0.5:
            fail("right drag: drawing moved by (%.2f, %.2f), expected (%g, %g)"
                 % (pixels["cx"] - pixels0["cx"], pixels["cy"] - pixels0["cy"], 40 * k, 24 * k))
        # shift + left drag pans too
        tools.drag(x, y, -10, 6, "left", modifiers=8)
        view = json.loads(tools.eval(VIEW_JS))
        if abs(view["panX"] - 30 * k) > 1e-6 or abs(view["panY"] - 30 * k) > 1e-6:
            fail("shift drag by (-10, 6): pan %s, expected (%g, %g)"
                 % ((view["panX"], view["panY"]), 30 * k, 30 * k))
        # a left drag turns: 0.01 rad per pixel
        tools.drag(x, y, 30, -20, "left")
        view = json.loads(tools.eval(VIEW_JS))
        if abs(view["yaw"] - (view0["yaw"] + 0.3)) > 1e-9 or \
                abs(view["pitch"] - (view0["pitch"] - 0.2)) > 1e-9:
            fail("left drag by (30, -20): yaw %g pitch %g, expected %g %g"
                 % (view["yaw"], view["pitch"], view0["yaw"] + 0.3, view0["pitch"] - 0.2))
        # the wheel zooms by exp(-deltaY / 1000), and the drawing grows
        before = json.loads(tools.eval(PIXELS_JS))
        tools.mouse("mouseWheel", x, y, deltaX=0, deltaY=-300)
        deadline = time.monotonic() + 30
        while abs(json.loads(tools.eval(VIEW_JS))["zoom"] - view0["zoom"]) < 1e-9:
            if time.monotonic() > deadline:
                fail("the wheel did not zoom")
            time.sleep(0.05)
        view = json.loads(tools.eval(VIEW_JS))
        want = view0["zoom"] * math.exp(0.3)
        if abs(view["zoom"] - want) > 1e-9:
            fail("wheel by -300: zoom %g, expected %g" % (view["zoom"], want))
        after = json.loads(tools.eval(PIXELS_JS))
        if not (after["w"] > before["w"] and after["h"] > before["h"]):
            fail("zooming in did not enlarge the drawing: %s then %s" % (before, after))
        # a double click puts the view back, and the drawing where it was
        tools.mouse("mousePressed", x, y, "left", 1, clicks=1)
        tools.mouse("mouseReleased", x, y, "left", 0, clicks=1)
        tools.mouse("mousePressed", x, y, "left", 1, clicks=2)
        tools.mouse("mouseReleased", x, y, "left", 0, clicks=2)
        view = json.loads(tools.eval(VIEW_JS))
        if view != view0:
            fail("double click: view %s, expected the initial %s" % (view, view0))
        if json.loads(tools.eval(PIXELS_JS)) != pixels0:
            fail("double click: the drawing is not the initial one")
        return pixels0["n"]
    finally:
        tools.close()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--salient", required=True)
    ap.add_argument("--chromium", required=True)
    args = ap.parse_args()
    base = os.environ.get("SALIENT_TEST_TMP") or None
    if base:
        os.makedirs(base, exist_ok=True)
    tmp = tempfile.mkdtemp(prefix="salient-browser-", dir=base)
    server = None
    try:
        meshes = os.path.join(tmp, "meshes")
        os.makedirs(meshes)
        # four stars and a second 3-limb star at another resolution
        for name, limbs, faces in [("s2", 2, 1000), ("s3", 3, 1000), ("s4", 4, 1000),
                                   ("s5", 5, 1000), ("s3b", 3, 1400)]:
            run([args.salient, "generate", "star", "--limbs", str(limbs),
                 "--faces", str(faces), "-o", os.path.join(meshes, name + ".ply")])
        db = os.path.join(tmp, "shapes.db")
        run([args.salient, "index", meshes, "--db", db, "--d2-pairs", "4096", "-q"])

        server = subprocess.Popen([args.salient, "serve", "--db", db, "--port", "0"],
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        line = server.stdout.readline().strip()
        prefix = "listening on http://127.0.0.1:"
        if not line.startswith(prefix) or not line.endswith("/"):
            fail("unexpected first line %r (stderr: %s)" % (line, server.stderr.read()))
        port = int(line[len(prefix):-1])
        root = "http://127.0.0.1:%d" % port

        with urllib.request.urlopen(root + "/api/models", timeout=TIMEOUT_S) as r:
            listing = json.load(r)
        models = listing["models"]
        by_name = {m["name"]: m for m in models}
        query = by_name["s3.ply"]
        with urllib.request.urlopen("%s/api/models/%d" % (root, query["id"]), timeout=TIMEOUT_S) as r:
            query_parts = len(json.load(r)["parts"])
        # what the page must show, from the API itself
        url = "%s/?id=%d&strategy=relation&top=5&rotation=accurate" % (root, query["id"])
        with urllib.request.urlopen(
                "%s/api/query?id=%d&strategy=relation&top=5&rotation=accurate" % (root, query["id"]),
                timeout=TIMEOUT_S) as r:
            expected = json.load(r)["results"]

        profile = os.path.join(tmp, "profile")
        dom_text = run([args.chromium, "--headless", "--no-sandbox", "--disable-gpu",
                        "--no-first-run", "--disable-extensions", "--user-data-dir=" + profile,
                        "--virtual-time-budget=20000", "--dump-dom", url])
        dom = Dom()
        dom.feed(dom_text)

        if dom.body_state != "ready":
            fail("page state %r, not ready:\n%s" % (dom.body_state, dom_text[:3000]))
        if len(dom.results) != 4:
            fail("%d result cards, expected 4 (5 models but the query)" % len(dom.results))
        for i, (card, want) in enumerate(zip(dom.results, expected)):
            if card["rank"] != str(i + 1) or card["id"] != str(want["id"]):
                fail("card %d is rank %s id %s, expected rank %d id %d"
                     % (i, card["rank"], card["id"], i + 1, want["id"]))
            shown = card["spans"].get("score", "")
            if shown != "%.4f" % want["score"]:
                fail("card %d shows score %r, expected %.4f" % (i, shown, want["score"]))
            if os.path.basename(want["path"]) not in card["spans"].get("path", ""):
                fail("card %d does not show the path %s" % (i, want["path"]))
        scores = [float(c["score"]) for c in dom.results]
        if scores != sorted(scores, reverse=True):
            fail("scores not in decreasing order: %s" % scores)
        if dom.results[0]["id"] != str(by_name["s3b.ply"]["id"]):
            fail("the other 3-limb star is not first: %s" % dom.results[0])
        if dom.part_rows != query_parts:
            fail("parts table has %d rows, the model %d parts" % (dom.part_rows, query_parts))
        if "s3.ply" not in dom.model_title:
            fail("model view shows %r, not the query" % dom.model_title)
        offered = [(v, t) for v, t in dom.strategies]
        listed = [(st["name"], st["description"]) for st in listing["strategies"]]
        if offered != listed or not listed:
            fail("the strategy choice offers %s, the server lists %s" % (offered, listed))

        # a query by upload, then its link in the browser
        upload = os.path.join(tmp, "upload.ply")
        run([args.salient, "generate", "star", "--limbs", "4", "--faces", "900",
             "-o", upload])
        with open(upload, "rb") as f:
            body = f.read()
        request = urllib.request.Request(
            root + "/api/query?name=upload.ply&strategy=d2&top=5", data=body,
            headers={"Content-Type": "application/octet-stream"}, method="POST")
        with urllib.request.urlopen(request, timeout=TIMEOUT_S) as r:
            posted = json.load(r)
        key = posted["query"]["upload"]
        link = "%s/?upload=%s&name=upload.ply&strategy=d2&top=5" % (root, key)
        linked = Dom()
        linked.feed(run([args.chromium, "--headless", "--no-sandbox", "--disable-gpu",
                         "--no-first-run", "--disable-extensions",
                         "--user-data-dir=" + profile, "--virtual-time-budget=20000",
                         "--dump-dom", link]))
        if linked.body_state != "ready":
            fail("upload link: page state %r, not ready" % linked.body_state)
        got = [c["id"] for c in linked.results]
        want = [str(r["id"]) for r in posted["results"]]
        if got != want:
            fail("upload link shows ids %s, the upload's answer %s" % (got, want))
        # the model view, driven as a user would drive it
        drawn = check_model_view(args.chromium, os.path.join(tmp, "profile-devtools"), url)
        # SIGTERM stops the server cleanly
        server.send_signal(signal.SIGTERM)
        code = server.wait(timeout=60)
        stderr = server.stderr.read()
        if code != 0 or "stopped" not in stderr:
            fail("server exit %d after SIGTERM: %s" % (code, stderr))
        print("ok: %d results in rank order, %d parts; upload link with %d results; "
              "model view (%d pixels) pans, turns, zooms and resets"
              % (len(dom.results), dom.part_rows, len(got), drawn))
    finally:
        if server is not None and server.poll() is None:
            server.send_signal(signal.SIGTERM)
            try:
                server.wait(timeout=30)
            except subprocess.TimeoutExpired:
                server.kill()
                server.wait()
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
