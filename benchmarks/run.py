"""``python -m benchmarks.run [NAME ...]``: every benchmark side by side (see harness.py)."""
from benchmarks.harness import main

if __name__ == "__main__":
    raise SystemExit(main())
