import sys

from nonprehensile.cli import main

sys.exit(main())
