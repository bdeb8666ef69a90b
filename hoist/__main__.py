import sys

from hoist.cli import main

sys.exit(main())
