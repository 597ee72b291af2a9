"""package_path.py: the scripts of this folder use the suspflow package of the source tree
(python/suspflow), and the module names they import stay those of the package's modules."""
import importlib
import os
import sys

PYTHON = os.path.join(os.path.dirname(os.path.dirname(os.path.realpath(__file__))), "python")
if PYTHON not in sys.path:
    sys.path.insert(0, PYTHON)


def alias(name, module):
    """Make the module imported as `name` the package's `module` itself."""
    sys.modules[name] = importlib.import_module(module)
