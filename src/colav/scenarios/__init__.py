"""Scenario builders: the training sea, the COLREG encounters, the curriculum, the real
coastlines and the AIS replay.

* :mod:`colav.scenarios.lanes` -- traffic-lane routing through the water, the shipped centre
  lines (``traffic_lanes.json``, rewritten by :func:`~colav.scenarios.lanes.write_lane_file` to a
  path the caller names), starboard offsets and timed tracks;
* :mod:`colav.scenarios.coastal` -- the three thesis coastline scenarios (Trondheim,
  Ørland-Agdenes, Froan) with synthetic traffic whose model is data (``coastal_traffic.json``,
  :mod:`colav.data.traffic`);
* :mod:`colav.scenarios.replay` -- the Göteborg real-encounter AIS replay;
* :mod:`colav.scenarios.random_sea` -- the training sea (``colav/MovingObstacles-v0``: random
  path, static circles, constant-velocity target ships; :class:`TrafficConfig
  <colav.scenarios.random_sea.TrafficConfig>`, :data:`~colav.scenarios.random_sea.MAX_OBJECTS`);
* :mod:`colav.scenarios.encounters` -- the COLREG encounters (specs, meeting-point placement,
  the rule-based :class:`~colav.scenarios.encounters.ReactiveTargetShips`);
* :mod:`colav.scenarios.curriculum` -- the training mixture of the two
  (``colav/Curriculum-v0``).

Nothing here imports :mod:`colav.envs`. The old import paths are kept as re-exports:
``colav.envs.coastal`` (lanes, coastal, replay), ``colav.envs.scenarios`` (the training sea,
plus the scenario protocol and the lookup of a scenario by name), ``colav.envs.encounters`` and
``colav.envs.curriculum``. Every scenario is registered in :data:`colav.registration.REGISTRY`.
"""
