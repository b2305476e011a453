"""python -m foldpath.cli"""

import sys

from . import main

sys.exit(main())
