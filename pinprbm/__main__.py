"""Allow ``python -m pinprbm``."""

import sys

from .cli import main

sys.exit(main())
