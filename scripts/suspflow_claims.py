"""suspflow_claims: the package module suspflow.claims (python/suspflow/claims.py) under this name."""
import package_path

package_path.alias(__name__, "suspflow.claims")
