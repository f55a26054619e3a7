"""Rangefinder suite: vectorised ray casting, logistic sector partition, feasibility pooling."""

from colav.sensing.rangefinder import (
    BatchScan,
    RayScan,
    SensorConfig,
    cast_rays,
    cast_rays_batch,
    ray_angles,
)
from colav.sensing.sectors import (
    feasibility_pooling,
    feasibility_pooling_reference,
    sector_partition,
)

__all__ = [
    "BatchScan", "RayScan", "SensorConfig", "cast_rays", "cast_rays_batch", "ray_angles",
    "sector_partition", "feasibility_pooling", "feasibility_pooling_reference",
]
