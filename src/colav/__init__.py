"""colav: COLREG-compliant collision avoidance for autonomous surface vessels with deep RL.

Frame and units: world x north, y east (m); heading clockwise from north (rad); body x forward,
y starboard; bearings positive to starboard; SI units throughout.
"""

from colav.agents import load_agent
from colav.registration import ENV_IDS, register_envs

__version__ = "0.1.0"
__all__ = ["ENV_IDS", "load_agent", "register_envs", "__version__"]

register_envs()
