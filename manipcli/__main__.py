"""``python -m manipcli``."""

from .launch import main

main()
