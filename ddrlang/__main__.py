import sys

from ddrlang.cli import main

sys.exit(main())
