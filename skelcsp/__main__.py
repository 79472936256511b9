import sys

from skelcsp.cli import main

sys.exit(main())
