"""``python -m jaxwheel.cli``: the same as the ``jaxwheel`` command."""

import sys

from . import main

sys.exit(main())
