"""The batched simulation core: one physics, sensing, reward and observation pipeline that steps
many env members with one set of array calls (:class:`colav.sim.batch.BatchSim`)."""

from colav.sim.batch import BatchSim

__all__ = ["BatchSim"]
