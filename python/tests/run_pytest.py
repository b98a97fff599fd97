#!/usr/bin/env python3
"""Run one pytest file for CTest: exit 77 (skipped) when pytest, NumPy or the built module are
missing, 1 when the test file itself is missing (a repository file: a failure, not a skip).

Usage: run_pytest.py [--unbuilt] TEST_FILE   (--unbuilt: the bindings were not configured)
"""
import importlib.util
import os
import sys


def main(argv):
    unbuilt = "--unbuilt" in argv
    files = [a for a in argv if not a.startswith("--")]
    if len(files) != 1:
        print("usage: run_pytest.py [--unbuilt] TEST_FILE", file=sys.stderr)
        return 2
    test_file = files[0]
    if not os.path.isfile(test_file):
        print(f"{test_file}: no such test file", file=sys.stderr)
        return 1
    if unbuilt:
        print("skipped: the Python bindings were not built (pybind11-dev missing)")
        return 77
    for module in ("pytest", "numpy"):
        if importlib.util.find_spec(module) is None:
            print(f"skipped: the Python module {module} is missing (Debian: python3-{module})")
            return 77
    import pytest
    return pytest.main(["-q", "-p", "no:cacheprovider", test_file])


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
