#!/usr/bin/python3
"""figures.py: the package's figures (suspflow.figures, also the command suspflow-figures)."""
import sys

import package_path

if __name__ == "__main__":
    from suspflow.figures import main
    sys.exit(main())
package_path.alias(__name__, "suspflow.figures")
