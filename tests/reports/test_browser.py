"""The report page in a real browser (headless Chromium, Debian's package): run by
`make check-browser` after `make report`.

- the first screen (1200 × 800) shows the headline section and Fig. 3.7, which come before
  the chapters in the document;
- every image loads;
- no request leaves the machine: the browser's network log (``--log-net-log``) holds no URL
  other than local files, and every address the page's elements name is a local file or an
  anchor (host names do not resolve in the browser used, so a request would also fail);
- screenshots of the first screen, wide and phone-width, are written to the report folder.

``MOTILITY_REPORT`` names another report folder than ``report/``.
"""
import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="Chromium is not installed (make check-browser installs it)")

WIDTH, HEIGHT = 1200, 800
PHONE = (390, 844)

#: runs in the wrapper page once the report has loaded in its iframe; the verdict goes into
#: the wrapper's DOM, which --dump-dom prints
PROBE = """
var f = document.getElementById('f');
f.onload = function () {
  var d = f.contentDocument, w = f.contentWindow;
  function box(el) { if (!el) return null; var r = el.getBoundingClientRect();
    return {top: r.top, bottom: r.bottom, left: r.left, right: r.right, width: r.width, height: r.height}; }
  var imgs = Array.prototype.slice.call(d.images);
  var ids = Array.prototype.slice.call(d.querySelectorAll('[id]')).map(function (e) { return e.id; });
  var result = {
    images: imgs.length,
    broken: imgs.filter(function (i) { return !(i.complete && i.naturalWidth > 0); }).map(function (i) { return i.src; }),
    addresses: Array.prototype.slice.call(d.querySelectorAll('[src],[href]')).map(function (e) {
      return e.getAttribute('src') || e.getAttribute('href'); }),
    ids: ids,
    headline: box(d.getElementById('headline')),
    headline_table: box(d.querySelector('#headline table')),
    headline_figure: box(d.querySelector('#headline-figure img')),
    headline_figure_src: (d.querySelector('#headline-figure img') || {}).src || null,
    scroll_width: d.documentElement.scrollWidth,
    too_wide: Array.prototype.slice.call(d.querySelectorAll('body *')).filter(function (e) {
      return e.getBoundingClientRect().right > w.innerWidth + 1; }).slice(0, 5).map(function (e) {
      return e.tagName + '#' + e.id + '.' + e.className + ' ' + (e.textContent || '').slice(0, 60); })
  };
  document.getElementById('out').textContent = JSON.stringify(result);
};
"""


def _report() -> Path:
    report = Path(os.environ.get("MOTILITY_REPORT", "report"))
    if not (report / "index.html").exists():
        pytest.skip(f"no {report}/index.html yet: run make report first")
    return report


def _flags(profile: Path) -> list[str]:
    return ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
            "--disable-background-networking", "--disable-component-update", "--disable-sync",
            "--disable-extensions", "--hide-scrollbars", "--allow-file-access-from-files",
            "--disable-default-apps", "--disable-domain-reliability", "--no-pings",
            "--disable-client-side-phishing-detection",
            "--disable-features=NetworkTimeServiceQuerying,OptimizationHints,MediaRouter,Translate,"
            "AutofillServerCommunication,CertificateTransparencyComponentUpdater",
            "--host-resolver-rules=MAP * ~NOTFOUND", f"--user-data-dir={profile}"]


def _probe(index: Path, tmp_path: Path, width: int, height: int) -> dict:
    wrapper = tmp_path / f"probe-{width}.html"
    wrapper.write_text(f"<!doctype html><body style='margin:0'><iframe id=f src='{index.as_uri()}' width={width} "
                       f"height={height} style='border:0'></iframe><pre id=out></pre><script>{PROBE}</script>")
    net_log = tmp_path / f"net-{width}.json"
    dom = subprocess.run([CHROMIUM, *_flags(tmp_path / "profile"), "--virtual-time-budget=20000",
                          f"--log-net-log={net_log}", "--dump-dom", wrapper.as_uri()],
                         capture_output=True, text=True, timeout=180).stdout
    found = re.search(r"<pre id=\"out\">(.*?)</pre>", dom, flags=re.S)
    assert found and found.group(1).strip(), dom[:2000]
    import html
    result = json.loads(html.unescape(found.group(1)))
    result["page_requests"] = _page_requests(net_log)
    return result


def _page_requests(net_log: Path) -> list[tuple[str, str]]:
    """(initiator, url) of every request a page started, from Chromium's network log.

    The browser's own requests (time, component updates) carry the initiator "not an origin"
    and are not the report's; a request from a page names its origin ("null" for a file)."""
    assert net_log.exists(), "Chromium wrote no network log"
    text = net_log.read_text()
    try:
        log = json.loads(text)
    except json.JSONDecodeError:   # the browser may end before closing the event list
        log = json.loads(text.rstrip().rstrip(",") + "]}")
    names = {code: name for name, code in log["constants"]["logEventTypes"].items()}
    requests = []
    for event in log["events"]:
        params = event.get("params", {})
        if names.get(event["type"]) == "URL_REQUEST_START_JOB" and "url" in params:
            if params.get("initiator") != "not an origin":
                requests.append((params.get("initiator"), params["url"]))
    return requests


def _screenshot(index: Path, tmp_path: Path, width: int, height: int, target: Path) -> None:
    shot = tmp_path / target.name
    subprocess.run([CHROMIUM, *_flags(tmp_path / "profile-shot"), f"--screenshot={shot}",
                    f"--window-size={width},{height}", "--virtual-time-budget=10000", index.as_uri()],
                   capture_output=True, timeout=180)
    assert shot.exists() and shot.stat().st_size > 10000, "no screenshot"
    shutil.copy(shot, target)


@pytest.fixture(scope="module")
def wide(tmp_path_factory):
    report = _report()
    tmp = tmp_path_factory.mktemp("browser")
    return report, _probe((report / "index.html").resolve(), tmp, WIDTH, HEIGHT)


def test_every_image_loads(wide):
    _, result = wide
    assert result["images"] >= 20 and result["broken"] == []


def test_no_request_leaves_the_machine(wide):
    _, result = wide
    for initiator, url in result["page_requests"]:
        assert url.startswith(("file://", "data:")), (initiator, url)
    for address in result["addresses"]:
        assert address.startswith("#") or not re.match(r"[a-zA-Z][\w+.-]*:|//", address), address


def test_first_screen_shows_the_headline_and_fig_3_7(wide):
    _, result = wide
    ids = result["ids"]
    assert ids.index("headline") < ids.index("headline-figure") < ids.index("chapter1")
    assert result["headline_figure_src"].endswith("fig3_7a.png")
    table, figure = result["headline_table"], result["headline_figure"]
    assert 0 <= result["headline"]["top"] < HEIGHT / 4
    for box in (table, figure):
        assert box["width"] > 200 and 0 <= box["top"] < HEIGHT and box["bottom"] <= HEIGHT + 1, box
    assert figure["left"] >= table["right"] - 1      # beside the table, not below it
    assert result["scroll_width"] <= WIDTH, result["too_wide"]     # nothing wider than the screen


def test_phone_width_stacks_the_headline_without_sideways_scrolling(tmp_path):
    report = _report()
    result = _probe((report / "index.html").resolve(), tmp_path, *PHONE)
    assert result["headline_figure"]["top"] >= result["headline_table"]["bottom"] - 1
    assert result["scroll_width"] <= PHONE[0], result["too_wide"]


def test_screenshots_are_written_to_the_report_folder(tmp_path):
    report = _report()
    index = (report / "index.html").resolve()
    _screenshot(index, tmp_path, WIDTH, HEIGHT, report / "screenshot.png")
    _screenshot(index, tmp_path, *PHONE, report / "screenshot-phone.png")
