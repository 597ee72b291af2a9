"""campaign_aggregate: the package module suspflow.campaign_aggregate (python/suspflow/campaign_aggregate.py) under this name."""
import package_path

package_path.alias(__name__, "suspflow.campaign_aggregate")
