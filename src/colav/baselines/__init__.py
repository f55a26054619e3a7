"""Classical COLAV baselines (numpy only): SB-MPC (Johansen, Perez, Cristofaro 2016), velocity
obstacles (Kuwata et al. 2014) and a COLREG rule state machine, as own-ship policies
(:class:`~colav.baselines.base.PlannerPolicy`) and as target-ship behaviours. The shared
pieces (the kinematic picture, the command, the course/speed controller) are in
:mod:`colav.baselines.base`."""

from colav.baselines.base import (
    KEEP,
    Command,
    ControllerConfig,
    CourseSpeedController,
    Planner,
    PlannerPolicy,
    ShipState,
    Traffic,
    own_picture,
)

__all__ = ["KEEP", "Command", "ControllerConfig", "CourseSpeedController", "Planner",
           "PlannerPolicy", "ShipState", "Traffic", "own_picture"]
