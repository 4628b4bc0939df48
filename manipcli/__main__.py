"""``python -m manipcli``."""

from .cli import main

main()
