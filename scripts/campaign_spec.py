"""campaign_spec: the package module suspflow.campaign_spec (python/suspflow/campaign_spec.py) under this name."""
import package_path

package_path.alias(__name__, "suspflow.campaign_spec")
