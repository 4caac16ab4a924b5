"""Test-wide settings: compiled characteristic functions are cached in a temporary directory
(never in the user's cache), shared by the whole session and by the commands it runs."""
import os
import tempfile

os.environ["MOTILITY_CACHE_DIR"] = tempfile.mkdtemp(prefix="motility-test-cache-")
