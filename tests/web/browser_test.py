#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The retrieval web interface in a real browser.

Generates a few stars with the salient program, indexes them, starts
`salient serve --port 0`, loads /?id=..&strategy=relation&top=5 in headless
Chromium (--dump-dom) and checks the DOM: the thumbnail view lists the
expected models in rank order with their scores, and the model view shows
the query model's parts table. Then it uploads a mesh through the API and
loads the page's link to that upload (/?upload=KEY): the page ranks the
models as the upload's answer did. The server is stopped whatever happens.

usage: browser_test.py --salient PATH --chromium PATH
"""
import argparse
import html.parser
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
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

    def handle_endtag(self, tag):
        if tag == "span":
            self._span = None
        if tag == "li":
            self._card = None
        if tag == "h2":
            self._in_title = False

    def handle_data(self, data):
        if self._card is not None and self._span:
            self._card["spans"][self._span] += data
        if self._in_title:
            self.model_title += data


def fail(message):
    print("FAIL: " + message, file=sys.stderr)
    sys.exit(1)


def run(cmd, **kw):
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=TIMEOUT_S, **kw)
    if r.returncode != 0:
        fail("%s: exit %d\n%s%s" % (" ".join(cmd), r.returncode, r.stdout, r.stderr))
    return r.stdout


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
            models = json.load(r)["models"]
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
        # SIGTERM stops the server cleanly
        server.send_signal(signal.SIGTERM)
        code = server.wait(timeout=60)
        stderr = server.stderr.read()
        if code != 0 or "stopped" not in stderr:
            fail("server exit %d after SIGTERM: %s" % (code, stderr))
        print("ok: %d results in rank order, %d parts; upload link with %d results"
              % (len(dom.results), dom.part_rows, len(got)))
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
