"""Loaders of the suites made of colav's registered scenarios: ``thesis`` and ``coastal``.

Their cases are *scenario cases* (:class:`colav.suites.cases.Case` with ``scenario`` set): each
runs the registered scenario exactly as its env id does, so the suite figures equal those of
``colav colreg-test`` and ``colav evaluate`` for the same seeds.
"""

from __future__ import annotations

from colav.suites.cases import Case

THESIS_SOURCE = ("Heiberg, A. (2020): COLREG-Compliance for Autonomous Surface Vehicles using "
                 "Deep Reinforcement Learning: Two approaches, master's thesis, NTNU, Table 4.1.1 "
                 "(head-on, crossings); overtaking and being overtaken added by colav")

_EXPECTED = {
    "head_on": ("Rule 14: alter to starboard, pass port to port.", "starboard"),
    "crossing_starboard": ("Rule 15/16: give way, early starboard turn, pass astern.",
                           "starboard"),
    "crossing_port": ("Rule 17: stand on; act only when the give-way ship does not, never by a "
                      "port turn towards it.", "stand-on"),
    "overtaking": ("Rule 13: keep clear of the ship overtaken, either side.", "either"),
    "overtaken": ("Rule 17: stand on while the faster ship overtakes.", "stand-on"),
}

_COASTAL = {
    "trondheim": "Trondheim harbour approach (thesis §4.1.3)",
    "orland_agdenes": "Ørland-Agdenes, the Trondheimsfjord mouth (thesis §4.1.3)",
    "froan": "Froan archipelago (thesis §4.1.3)",
}


def thesis_cases() -> list[Case]:
    """The five encounter scenarios (:data:`colav.scenarios.encounters.SPECS`)."""
    from colav.scenarios.encounters import SPECS

    out = []
    for name, spec in SPECS.items():
        expected, manoeuvre = _EXPECTED[name]
        out.append(Case(
            suite="thesis", id=name, source=THESIS_SOURCE, description=spec.description,
            expected=expected, expected_manoeuvre=manoeuvre, collision_course=True,
            scenario=name, params={"situation": spec.situation, "bearing": spec.bearing,
                                   "course": spec.course}))
    return out


def coastal_cases() -> list[Case]:
    """The three real-coastline areas; their traffic is synthetic (drawn from a model)."""
    from colav.scenarios.coastal import OSM_ATTRIBUTION, SYNTHETIC_NOTE

    return [Case(suite="coastal", id=name, source=f"{desc}; land {OSM_ATTRIBUTION}",
                 description=f"{desc}. {SYNTHETIC_NOTE}", expected="Avoid land and traffic; "
                 "COLREG duties towards every ship met.", expected_manoeuvre="none",
                 collision_course=False, synthetic_traffic=True, scenario=name)
            for name, desc in _COASTAL.items()]
