"""campaign_archive: the package module suspflow.campaign_archive (python/suspflow/campaign_archive.py) under this name."""
import package_path

package_path.alias(__name__, "suspflow.campaign_archive")
