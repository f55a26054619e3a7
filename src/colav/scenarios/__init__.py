"""Scenario builders that are data-driven: the real coastlines and the AIS replay.

* :mod:`colav.scenarios.lanes` -- traffic-lane routing through the water, the shipped centre
  lines (``traffic_lanes.json``, rewritten by :func:`~colav.scenarios.lanes.write_lane_file` to a
  path the caller names), starboard offsets and timed tracks;
* :mod:`colav.scenarios.coastal` -- the three thesis coastline scenarios (Trondheim,
  Ørland-Agdenes, Froan) with synthetic traffic whose model is data (``coastal_traffic.json``,
  :mod:`colav.data.traffic`);
* :mod:`colav.scenarios.replay` -- the Göteborg real-encounter AIS replay.

The training sea (:mod:`colav.envs.scenarios`), the curriculum and the COLREG encounters
(:mod:`colav.envs.encounters`) still live under :mod:`colav.envs`; ``colav.envs.coastal`` is
kept as the old import path of everything here. Every scenario is registered in
:data:`colav.registration.REGISTRY`.
"""
