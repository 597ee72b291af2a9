"""suspflow_analysis: the package module suspflow.analysis (python/suspflow/analysis.py) under this name."""
import package_path

package_path.alias(__name__, "suspflow.analysis")
