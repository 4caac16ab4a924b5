"""The report page in a real browser: run by `make check-browser`."""
import shutil
import subprocess
from pathlib import Path

import pytest

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="Chromium is not installed (make check-browser installs it)")


def test_every_image_loads_and_screenshot(tmp_path):
    report = Path("report")
    if not (report / "index.html").exists():
        pytest.skip("no report/ yet: run make report first")
    # Inline a script via --dump-dom on a wrapper page that reports image status.
    wrapper = tmp_path / "check.html"
    index = (report / "index.html").resolve()
    wrapper.write_text(f"""<!doctype html><iframe id=f src="{index.as_uri()}" width=1200 height=800></iframe>
<script>document.getElementById('f').onload=function(){{var d=this.contentDocument;var imgs=[...d.images];
var bad=imgs.filter(i=>!(i.complete&&i.naturalWidth>0)).map(i=>i.src);
document.title='IMAGES '+imgs.length+' BAD '+bad.length;document.body.setAttribute('data-bad',bad.join(' '));}}</script>""")
    flags = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
             "--disable-background-networking", "--disable-component-update", "--disable-sync",
             "--allow-file-access-from-files", f"--user-data-dir={tmp_path / 'profile'}"]
    dom = subprocess.run([CHROMIUM, *flags, "--virtual-time-budget=15000", "--dump-dom", wrapper.as_uri()],
                         capture_output=True, text=True, timeout=120).stdout
    assert "IMAGES" in dom and " BAD 0" in dom, dom[:2000]
    shot = tmp_path / "report.png"
    subprocess.run([CHROMIUM, *flags, f"--screenshot={shot}", "--window-size=1200,3000", index.as_uri()],
                   capture_output=True, timeout=120)
    assert shot.exists() and shot.stat().st_size > 10000
    shutil.copy(shot, report / "screenshot.png")
