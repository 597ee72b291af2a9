"""campaign_local: the package module suspflow.campaign_local (python/suspflow/campaign_local.py) under this name."""
import package_path

package_path.alias(__name__, "suspflow.campaign_local")
