"""A quick report built once per test session, for tests that read its figures' data."""
import os
import subprocess
import sys

import pytest


@pytest.fixture(scope="session")
def quick_report_dir(tmp_path_factory):
    """Folder of ``motility report --quick`` (its own cache); fails the test if the build fails."""
    out = tmp_path_factory.mktemp("quick-report") / "report"
    env = dict(os.environ, MOTILITY_CACHE=str(out.parent / "cache"))
    proc = subprocess.run([sys.executable, "-m", "continuation.cli", "report", "--quick", "--out", str(out)],
                          capture_output=True, text=True, env=env, timeout=1200)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return out
