"""campaign_root: the package module suspflow.campaign_root (python/suspflow/campaign_root.py) under this name."""
import package_path

package_path.alias(__name__, "suspflow.campaign_root")
