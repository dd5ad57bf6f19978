"""Run the Python package's tests with pytest; exit 77 (CTest: skipped)
when numpy or pytest is not installed for this interpreter."""
import sys

try:
    import numpy  # noqa: F401
    import pytest
except ImportError as e:
    print("skipped: %s (install python3-numpy and python3-pytest)" % e)
    sys.exit(77)
sys.exit(pytest.main(["-q", "-p", "no:cacheprovider", sys.argv[1]]))
