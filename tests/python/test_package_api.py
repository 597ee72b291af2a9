#!/usr/bin/python3
"""The package's public face without the compiled engine: its version is the project's and the
package's, and dir() lists the engine's names, which load on first use.

    /usr/bin/python3 tests/python/test_package_api.py
"""
import os
import re
import sys
import tomllib
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "python"))
import suspflow  # noqa: E402


class PackageApi(unittest.TestCase):
    def test_the_version_is_the_projects_and_the_packages(self):
        with open(os.path.join(ROOT, "CMakeLists.txt")) as f:
            project = re.search(r"project\(suspflow VERSION ([0-9.]+)", f.read()).group(1)
        with open(os.path.join(ROOT, "python", "pyproject.toml"), "rb") as f:
            package = tomllib.load(f)["project"]["version"]
        self.assertEqual(suspflow.__version__, project)
        self.assertEqual(suspflow.__version__, package)

    def test_dir_lists_every_public_name(self):
        names = dir(suspflow)
        for name in suspflow.__all__ + ["scene_text"]:
            self.assertIn(name, names)
        self.assertNotIn("simulation", sys.modules.get("suspflow", suspflow).__dict__,
                         "dir() must not load the engine")


if __name__ == "__main__":
    unittest.main(verbosity=2)
