"""Rangefinder suite: vectorised ray casting, logistic sector partition, feasibility pooling."""

from colav.sensing.rangefinder import RayScan, SensorConfig, cast_rays, ray_angles
from colav.sensing.sectors import (
    feasibility_pooling,
    feasibility_pooling_reference,
    sector_partition,
)

__all__ = [
    "RayScan", "SensorConfig", "cast_rays", "ray_angles", "sector_partition",
    "feasibility_pooling", "feasibility_pooling_reference",
]
