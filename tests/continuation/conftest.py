"""Engine tests. This folder is on sys.path (pytest's prepend import mode), so the tests in its
subfolders share ``pendulum_fixture``."""
