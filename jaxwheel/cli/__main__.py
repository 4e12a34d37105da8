"""``python -m jaxwheel.cli``: the same as the ``jaxwheel`` command."""

from . import console_main

console_main()
