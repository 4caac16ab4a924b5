import sys

from continuation.cli import main

sys.exit(main())
