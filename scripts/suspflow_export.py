"""suspflow_export: the package module suspflow.export (python/suspflow/export.py) under this name."""
import package_path

package_path.alias(__name__, "suspflow.export")
