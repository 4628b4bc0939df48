"""Run the manipcli of another tree with this Python's packages: ``python bench/tree.py TREE
(-m manipcli ARGS... | SCRIPT ARGS...)``.

Run from this project's directory (as the benchmarks are), ``import manipcli`` would find this
tree first (the working directory, then the install); this launcher puts ``TREE`` before both,
so that ``bench/run.py`` can measure a revision checked out beside the tree in the same run.
"""

from __future__ import annotations

import runpy
import sys


def main() -> None:
    tree, *rest = sys.argv[1:]
    sys.path.insert(0, tree)
    if rest[:2] == ["-m", "manipcli"]:
        sys.argv = ["manip", *rest[2:]]
        runpy.run_module("manipcli", run_name="__main__", alter_sys=True)
    else:
        sys.argv = rest
        runpy.run_path(rest[0], run_name="__main__")


if __name__ == "__main__":
    main()
