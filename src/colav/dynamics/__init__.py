"""Own-ship dynamics: CyberShip II 3-DOF models, actuators, integrators (numpy/scipy only)."""

from colav.dynamics.cybership2 import VesselConfig, VesselModel, VesselState
from colav.dynamics.integrators import euler_step, rk4_step

__all__ = ["VesselConfig", "VesselModel", "VesselState", "euler_step", "rk4_step"]
