"""campaign_slurm: the package module suspflow.campaign_slurm (python/suspflow/campaign_slurm.py) under this name."""
import package_path

package_path.alias(__name__, "suspflow.campaign_slurm")
