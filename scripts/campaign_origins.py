"""campaign_origins: the package module suspflow.campaign_origins (python/suspflow/campaign_origins.py) under this name."""
import package_path

package_path.alias(__name__, "suspflow.campaign_origins")
