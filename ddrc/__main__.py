import sys

from ddrc.cli import main

sys.exit(main())
