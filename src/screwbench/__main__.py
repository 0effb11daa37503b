import sys

from screwbench.cli import main

sys.exit(main())
