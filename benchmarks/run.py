"""``python -m benchmarks.run [NAME ...] [-n N]``: what ``make bench`` runs.

Every benchmark (or the named ones) side by side, with the ratio to the medians stored by the
last run, which this run then replaces; the README's tables are regenerated (see harness.py).
"""
import sys

from benchmarks.harness import main

if __name__ == "__main__":
    raise SystemExit(main(["--save", "--readme", *sys.argv[1:]]))
