"""What the tests of this folder's scripts share: a script loaded as a module
(its file name has dashes, so it cannot be imported by name) and a counted
check that prints what failed."""
import importlib.util
import os

_here = os.path.dirname(os.path.abspath(__file__))
failures = 0


def load(filename, name):
    """The script `filename` of this folder, loaded as module `name`."""
    spec = importlib.util.spec_from_file_location(name, os.path.join(_here, filename))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def check(ok, what):
    global failures
    if not ok:
        print("FAIL: " + what)
        failures += 1
