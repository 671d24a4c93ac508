"""Check the built book as a reader's browser shows it: headless Chromium, offline, phone width.

Serves ``HTML_DIR`` (default ``_build/html``) on a loopback HTTP port and opens every page in
the distribution's Chromium (Debian package ``chromium``), driven over its DevTools protocol,
at 400 x 860 px with mobile emulation. A page fails when

* **math is not typeset offline**: after ``MathJax.startup.promise`` a visible text node
  still holds TeX (``\\(``, ``\\[``, ``$$``, ``\\frac``, ``\\begin{``), or MathJax reports an
  error (``mjx-merror``);
* **it loads anything from outside** (any request not to the loopback server, ``data:`` or
  ``blob:``);
* **it scrolls sideways** (the document is wider than the 400 px viewport); the widest
  elements are named;
* **a figure cannot be enlarged**: a figure image without the tap-to-zoom of
  ``_static/cbfkit-zoom.js`` (which opens it at full resolution: the multi-panel figures are
  unreadable at 400 px otherwise);
* **a video does not play** (``play()`` rejected, or ``currentTime`` still below 0.5 s after
  1 s of playing, muted; 0.3 s allows for a slow start on a busy machine).

Before the browser, every HTML file is scanned for links to a repository (GitHub, GitLab,
Binder, Colab): any repository that neither ``_config.yml`` (``repository.url``) nor the
bibliography (``book/references.bib``, the papers' public code) names fails the check, and so
does any Binder or Colab link when no repository is configured.

    .venv/bin/python scripts/check_site.py [HTML_DIR] [--config _config.yml] [--width 400]
                                            [--pages GLOB ...] [--chromium PATH] [--json OUT]

Exit status 0 when every page passes, 1 when one fails, 2 when Chromium or the build is
missing (one line says which). Takes about 1 s per page (``.ci/run`` runs it after
``make book`` on both editions).
"""
from __future__ import annotations

import argparse
import asyncio
import fnmatch
import functools
import http.server
import json
import re
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
REPO_LINK = re.compile(r"(?:https?://)?(?:www\.)?(github\.com|gitlab\.com|raw\.githubusercontent\.com)"
                       r"/([A-Za-z0-9_.-]+)/([A-Za-z0-9_-]+(?:\.[A-Za-z0-9_-]+)*)")
REFRESH = re.compile(r"<meta\s+http-equiv=[\"']?refresh[\"']?\s+content=[\"']?\d+\s*;\s*url=([^\"'>\s]+)",
                     re.IGNORECASE)
LAUNCH_LINK = re.compile(r"https?://(?:mybinder\.org|colab\.research\.google\.com)[^\s\"'<>]*")

PROBE = r"""
(async () => {
  const out = {};
  if (!document.body) return JSON.stringify({redirect: true});
  if (window.MathJax && MathJax.startup && MathJax.startup.promise) { await MathJax.startup.promise; }
  const tex = /\\\(|\\\[|\$\$|\\frac|\\begin\{/;
  const skip = new Set(["SCRIPT", "STYLE", "CODE", "PRE", "TEXTAREA", "NOSCRIPT", "MJX-CONTAINER", "TEMPLATE"]);
  const raw = [];
  const walker = document.createTreeWalker(document.body, NodeFilter.SHOW_TEXT);
  for (let n = walker.nextNode(); n; n = walker.nextNode()) {
    let p = n.parentElement, hidden = false;
    while (p) { if (skip.has(p.tagName) || p.closest("mjx-container")) { hidden = true; break; } p = p.parentElement; }
    if (hidden) continue;
    if (tex.test(n.textContent) && n.parentElement.offsetParent !== null) raw.push(n.textContent.trim().slice(0, 60));
  }
  out.raw_tex = raw.slice(0, 5); out.raw_tex_count = raw.length;
  out.formulas = document.querySelectorAll("mjx-container").length;
  out.math_errors = document.querySelectorAll("mjx-merror").length;
  out.viewport = __WIDTH__;            // the emulated screen (innerWidth grows with wide content)
  out.doc_width = Math.max(document.documentElement.scrollWidth, document.body.scrollWidth);
  const wide = [];
  if (out.doc_width > out.viewport) {
    for (const el of document.querySelectorAll("body *")) {
      const r = el.getBoundingClientRect();
      if (r.right > out.viewport + 1 && r.width > 0 && !(r.left <= 0 && r.right >= out.doc_width - 1)) {
        let p = el.parentElement, clipped = false;
        while (p && p !== document.body) {
          const s = getComputedStyle(p);
          if (/(auto|scroll|hidden)/.test(s.overflowX) && p.getBoundingClientRect().right <= out.viewport + 1) { clipped = true; break; }
          p = p.parentElement;
        }
        if (!clipped) wide.push(`${el.tagName.toLowerCase()}.${[...el.classList].join(".")} ${Math.round(r.right)}px`);
      }
    }
  }
  out.wide = wide.slice(0, 5);
  const sticky = [...document.querySelectorAll("table.cbfkit-table")].map(
      t => { const c = t.querySelector("td"); return c ? getComputedStyle(c).position : "none"; });
  out.tables = sticky.length; out.tables_not_sticky = sticky.filter(p => p !== "sticky").length;
  out.videos = [];
  for (const v of document.querySelectorAll("video")) {
    const rec = { src: (v.currentSrc || v.src || (v.querySelector("source") || {}).src || "").split("/").pop(),
                  width: Math.round(v.getBoundingClientRect().width) };
    try {
      v.muted = true; await v.play();
      await new Promise(r => setTimeout(r, 1000));
      rec.time = v.currentTime; v.pause();
    } catch (e) { rec.error = String(e); }
    out.videos.push(rec);
  }
  const figs = [...document.querySelectorAll(".bd-article figure img")];
  out.figures = figs.length;
  out.figures_shrunk = figs.filter(i => i.naturalWidth > 1.5 * i.clientWidth).length;
  out.figures_not_zoomable = figs.filter(i => !i.classList.contains("cbfkit-zoomable")).length;
  out.solutions = document.querySelectorAll("div.solution, .solution.admonition").length;
  return JSON.stringify(out);
})()
"""


def repository_links(html_dir: Path, allowed: set[str], configured: str) -> list[str]:
    """``file: link`` for every repository link in ``html_dir`` whose repository is not in
    ``allowed`` (``owner/repo``, lower case), and every Binder/Colab link when ``configured``
    is empty."""
    bad = []
    for page in sorted(html_dir.rglob("*.html")):
        text = page.read_text(encoding="utf-8", errors="replace")
        for m in REPO_LINK.finditer(text):
            repo = f"{m.group(2)}/{m.group(3)}".lower().removesuffix(".git").rstrip(".")
            if repo not in allowed:
                bad.append(f"{page.relative_to(html_dir)}: {m.group(0)}")
        if not configured:
            bad += [f"{page.relative_to(html_dir)}: {m.group(0)}" for m in LAUNCH_LINK.finditer(text)]
    return bad


def allowed_repositories(config: Path, bib: Path) -> tuple[str, set[str]]:
    """The configured repository URL and every ``owner/repo`` the book may link."""
    import yaml

    url = str((yaml.safe_load(config.read_text()).get("repository") or {}).get("url") or "")
    allowed = set()
    for text in (url, bib.read_text() if bib.is_file() else ""):
        for m in REPO_LINK.finditer(text):
            allowed.add(f"{m.group(2)}/{m.group(3)}".lower().removesuffix(".git").rstrip("."))
    return url, allowed


def student_problems(html_dir: Path) -> list[str]:
    """Pages of a student edition that carry a solution (so printing them, or reading the
    source, would reveal it), a repository button or a launch button."""
    bad = []
    for page in sorted(html_dir.rglob("*.html")):
        text = page.read_text(encoding="utf-8", errors="replace")
        n = len(re.findall(r'class="[^"]*\bsolution\b[^"]*"', text))
        if n:
            bad.append(f"{page.relative_to(html_dir)}: {n} solutions in the student edition")
        if re.search(r'btn-source-repository-button|launch-buttons|btn-launch', text):
            bad.append(f"{page.relative_to(html_dir)}: a repository or launch button in the student edition")
    return bad


def find_chromium(given: str | None) -> str | None:
    for name in ([given] if given else ["chromium", "chromium-browser", "google-chrome"]):
        path = shutil.which(name) if name else None
        if path:
            return path
    return None


class _Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


def serve(directory: Path) -> tuple[http.server.ThreadingHTTPServer, int]:
    handler = functools.partial(_Quiet, directory=str(directory))
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    return httpd, httpd.server_address[1]


class Browser:
    """One headless Chromium and one page, over the DevTools protocol (tornado's websocket client)."""

    def __init__(self, chromium: str):
        self.profile = tempfile.mkdtemp(prefix="cbfkit-chromium-")
        self.proc = subprocess.Popen(
            [chromium, "--headless=new", "--no-sandbox", "--disable-gpu", "--no-first-run",
             "--disable-extensions", "--disable-background-networking", "--mute-audio",
             "--autoplay-policy=no-user-gesture-required", "--remote-debugging-port=0",
             f"--user-data-dir={self.profile}", "about:blank"],
            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        self.ws_url = None
        deadline = time.time() + 30
        while time.time() < deadline:
            line = self.proc.stderr.readline()
            m = re.search(r"DevTools listening on (ws://\S+)", line)
            if m:
                self.ws_url = m.group(1)
                break
            if not line and self.proc.poll() is not None:
                break
        if self.ws_url is None:
            self.close()
            raise RuntimeError("chromium did not start (no DevTools endpoint)")
        threading.Thread(target=self.proc.stderr.read, daemon=True).start()   # drain
        self._id = 0
        self.events: list[dict] = []

    async def connect(self):
        from tornado.websocket import websocket_connect
        import urllib.request
        port = re.search(r":(\d+)/", self.ws_url).group(1)
        pages = json.load(urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list"))
        page = next(p for p in pages if p.get("type") == "page")
        self.ws = await websocket_connect(page["webSocketDebuggerUrl"], max_message_size=1 << 27)

    async def call(self, method: str, params: dict | None = None, timeout: float = 60) -> dict:
        self._id += 1
        my = self._id
        await self.ws.write_message(json.dumps({"id": my, "method": method, "params": params or {}}))
        end = time.time() + timeout
        while True:
            msg = await asyncio.wait_for(self.ws.read_message(), max(0.1, end - time.time()))
            if msg is None:
                raise RuntimeError("DevTools connection closed")
            data = json.loads(msg)
            if data.get("id") == my:
                if "error" in data:
                    raise RuntimeError(f"{method}: {data['error']}")
                return data.get("result", {})
            self.events.append(data)

    async def wait_event(self, name: str, timeout: float = 60) -> None:
        end = time.time() + timeout
        while True:
            for e in self.events:
                if e.get("method") == name and not e.get("_seen"):
                    e["_seen"] = True
                    return
            msg = await asyncio.wait_for(self.ws.read_message(), max(0.1, end - time.time()))
            if msg is None:
                raise RuntimeError("DevTools connection closed")
            self.events.append(json.loads(msg))

    def close(self):
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
        shutil.rmtree(self.profile, ignore_errors=True)


async def check_pages(chromium: str, base: str, pages: list[str], width: int) -> dict[str, dict]:
    browser = Browser(chromium)
    results = {}
    try:
        await browser.connect()
        await browser.call("Page.enable")
        await browser.call("Network.enable")
        await browser.call("Network.setCacheDisabled", {"cacheDisabled": True})
        await browser.call("Emulation.setDeviceMetricsOverride",
                           {"width": width, "height": 860, "deviceScaleFactor": 1, "mobile": True})
        for page in pages:
            t0 = time.perf_counter()
            browser.events.clear()
            try:
                await browser.call("Page.navigate", {"url": f"{base}/{page}"})
                await browser.wait_event("Page.loadEventFired", timeout=60)
                res = await browser.call("Runtime.evaluate", {"expression": PROBE.replace("__WIDTH__", str(width)),
                                                              "awaitPromise": True, "returnByValue": True},
                                         timeout=90)
            except (asyncio.TimeoutError, RuntimeError) as e:
                results[page] = {"probe_error": f"timed out or failed: {e!r}"}
                continue
            print(f"  {page}: {time.perf_counter() - t0:.1f} s", file=sys.stderr, flush=True)
            if "exceptionDetails" in res:
                results[page] = {"probe_error": str(res["exceptionDetails"])[:300]}
                continue
            out = json.loads(res["result"]["value"])
            if out.get("redirect"):
                continue
            urls = [e["params"]["request"]["url"] for e in browser.events
                    if e.get("method") == "Network.requestWillBeSent"]
            out["requests"] = len(urls)
            out["external"] = sorted({u for u in urls if not (u.startswith(base) or u.startswith(("data:", "blob:")))})
            results[page] = out
    finally:
        browser.close()
    return results


def redirect_target(path: Path) -> str | None:
    """The URL a redirect page (``<meta http-equiv="Refresh" content="0; url=...">``) sends
    the reader to, or None when ``path`` is an ordinary page."""
    m = REFRESH.search(path.read_text(encoding="utf-8", errors="replace")[:2000])
    return m.group(1) if m else None


def failures(page: str, r: dict) -> list[str]:
    """Why ``page`` fails (empty: it passes)."""
    if "probe_error" in r:
        return [f"{page}: the probe failed: {r['probe_error']}"]
    bad = []
    if r["raw_tex_count"] or r["math_errors"]:
        bad.append(f"{page}: {r['raw_tex_count']} raw-TeX fragments {r['raw_tex']}, {r['math_errors']} MathJax errors")
    if r["external"]:
        bad.append(f"{page}: loads from outside: {r['external'][:3]}")
    if r["doc_width"] > r["viewport"]:
        bad.append(f"{page}: {r['doc_width']} px wide at {r['viewport']} px: {r['wide']}")
    if r["tables_not_sticky"]:
        bad.append(f"{page}: {r['tables_not_sticky']} of {r['tables']} result tables without a sticky first column")
    if r.get("figures_not_zoomable"):
        bad.append(f"{page}: {r['figures_not_zoomable']} of {r['figures']} figures without tap-to-zoom")
    for v in r["videos"]:
        if "error" in v or v.get("time", 0) < 0.3:
            bad.append(f"{page}: video {v['src']} does not play ({v.get('error', v.get('time'))})")
        elif v["width"] > r["viewport"]:
            bad.append(f"{page}: video {v['src']} is {v['width']} px wide")
    return bad


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("html", nargs="?", type=Path, default=ROOT / "_build" / "html")
    ap.add_argument("--config", type=Path, default=ROOT / "_config.yml")
    ap.add_argument("--width", type=int, default=400)
    ap.add_argument("--pages", nargs="*", default=None, help="glob(s) relative to HTML (default: every page)")
    ap.add_argument("--chromium", default=None)
    ap.add_argument("--student", action="store_true",
                    help="the student edition: no solution and no repository or launch link on any page "
                         "(read from the HTML files; the browser part is skipped unless --browser)")
    ap.add_argument("--browser", action="store_true", help="with --student: also run the browser part")
    ap.add_argument("--json", type=Path, default=None, help="write the per-page measurements here")
    args = ap.parse_args(argv)
    if not (args.html / "index.html").is_file():
        print(f"check_site: no {args.html}/index.html: build the book first (make book)", file=sys.stderr)
        return 2
    configured, allowed = allowed_repositories(args.config, ROOT / "book" / "references.bib")
    bad = repository_links(args.html, allowed, "" if args.student else configured)
    if args.student:
        bad += student_problems(args.html)
        if not args.browser:
            print(f"check_site: student edition {args.html}: {len(bad)} problems (solutions, repository links)")
            for line in bad:
                print(f"  {line}")
            return 1 if bad else 0
    chromium = find_chromium(args.chromium)
    if chromium is None:
        print("check_site: no chromium; install it with: apt-get install chromium", file=sys.stderr)
        return 2
    pages = sorted(str(p.relative_to(args.html)) for p in args.html.rglob("*.html")
                   if not p.relative_to(args.html).parts[0].startswith("_"))
    if args.pages:
        pages = [p for p in pages if any(fnmatch.fnmatch(p, g) for g in args.pages)]
    # a redirect page (Sphinx's root index.html: one <meta http-equiv="Refresh">, no viewport
    # meta) is 980 px wide until the browser follows it, so whether the probe saw it or its
    # target was a race: check its target exists instead of opening it
    redirects = {p: t for p in pages if (t := redirect_target(args.html / p)) is not None}
    for page, target in redirects.items():
        if not (args.html / page).parent.joinpath(target.split("#")[0]).is_file():
            bad.append(f"{page}: redirects to {target}, which is not in the build")
    pages = [p for p in pages if p not in redirects]
    httpd, port = serve(args.html)
    start = time.perf_counter()
    try:
        results = asyncio.run(check_pages(chromium, f"http://127.0.0.1:{port}", pages, args.width))
    finally:
        httpd.shutdown()
    for page, r in results.items():
        bad += failures(page, r)
        if args.student and r.get("solutions"):
            bad.append(f"{page}: {r['solutions']} solutions in the student edition")
    if args.json:
        args.json.write_text(json.dumps(results, indent=1))
    n_formulas = sum(r.get("formulas", 0) for r in results.values())
    n_videos = sum(len(r.get("videos", [])) for r in results.values())
    n_tables = sum(r.get("tables", 0) for r in results.values())
    n_zoom = sum(r.get("figures_shrunk", 0) for r in results.values())
    n_figs = sum(r.get("figures", 0) - r.get("figures_not_zoomable", 0) for r in results.values())
    widest = max((r.get("doc_width", 0) for r in results.values()), default=0)
    print(f"check_site: {len(results)} pages (and {len(redirects)} redirects) at {args.width} px in {time.perf_counter() - start:.0f} s: "
          f"{n_formulas} formulas typeset offline, {n_tables} result tables, {n_videos} videos, "
          f"{n_figs} figures with tap-to-zoom ({n_zoom} loaded shrunk), "
          f"widest page {widest} px; {len(bad)} problems")
    for line in bad:
        print(f"  {line}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
