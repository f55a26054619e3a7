r"""The Imazu (1987) suites: ``imazu`` (canonical geometry) and ``imazu-colavsim``.

``imazu`` (:func:`imazu_cases`) reads ``data/imazu.json``: the 22 cases of Imazu's problem as
tabulated by Sawada, Sato & Majima (2021), J. Mar. Sci. Technol. 26:509-524, Table 4, with the
target courses of TUD_RL (https://github.com/MarWaltz/TUD_RL,
``tud_rl/envs/_envs/MMG_Imazu.py``). It is a common-CPA construction: the own ship heads 000 deg
at full thrust (10 m/s) and every target, of course ``psi`` and speed ratio ``k``, meets the own
ship's no-action position at one common time ``T``, so it starts at

    p_TS(0) - p_OS(0) = U T (1 - k cos psi, -k sin psi)    (x north, y east),

bearing ``atan2(-k sin psi, 1 - k cos psi)`` and range ``U T sqrt(1 - 2 k cos psi + k^2)``.
:class:`~colav.suites.scenario.CaseScenario` picks ``T`` per case so that the nearest target's
hull starts just outside the 1.5 km sensor (:func:`scaling_table`). Every choice (case 12, the
duplicates 8 = 5 and 22 = 15, the slow-ship ratio 0.7, hull sizes) is in docs/suites.md.

``imazu-colavsim`` (:func:`imazu_colavsim_cases`) reads colav-simulator's own Imazu files
(``data/imazu_colavsim/imazu01..22.yaml``, copied unchanged from
https://github.com/NTNU-TTO/SFI-AutoShip-COLAV-simulator ``scenarios/imazu_cases/``, MIT, licence
file next to them) with :func:`colav.suites.colavsim.read_colavsim_yaml`, so that figures can be
compared with that project. Its expected behaviour and target roles per case are in
``data/imazu_colavsim/colav_annotations.json``. It needs pyyaml (the ``suites`` extra).

``python -m colav.suites.imazu`` prints the scaling table of docs/suites.md.
"""

from __future__ import annotations

import json
from dataclasses import replace

from colav.suites.cases import CaseError, TargetSpec, load_suite_file

COLAVSIM_DIR = "imazu_colavsim"
"""Folder of the colav-simulator files under :data:`colav.suites.DATA_DIR`."""

COLAVSIM_SOURCE = ("Imazu, H. (1987): Research on collision avoidance manoeuvre, Tokyo "
                   "University of Mercantile Marine (in Japanese), in colav-simulator's version: "
                   "NTNU TTO, SFI-AutoShip-COLAV-simulator (MIT), "
                   "https://github.com/NTNU-TTO/SFI-AutoShip-COLAV-simulator, "
                   "scenarios/imazu_cases/{file} (commit af85408)")


def _data_dir():
    from colav.suites import DATA_DIR

    return DATA_DIR


def imazu_cases() -> list:
    """The 22 canonical Imazu cases (``data/imazu.json``)."""
    sf = load_suite_file(_data_dir() / "imazu.json")
    if sf.name != "imazu":
        raise CaseError(f"{sf.path}: suite is {sf.name!r}, expected 'imazu'")
    return list(sf.cases)


def imazu_colavsim_cases() -> list:
    """colav-simulator's 22 Imazu files in colav's conventions (needs pyyaml)."""
    from colav.suites.colavsim import read_colavsim_yaml

    folder = _data_dir() / COLAVSIM_DIR
    ann_path = folder / "colav_annotations.json"
    ann = json.loads(ann_path.read_text())
    out = []
    for n in range(1, 23):
        key = f"imazu{n:02d}"
        a = ann.get(key)
        where = f"{ann_path}: {key}"
        if not isinstance(a, dict):
            raise CaseError(f"{where}: missing (one entry per case file)")
        for f in ("description", "expected", "expected_manoeuvre", "roles"):
            if f not in a:
                raise CaseError(f"{where}.{f}: required")
        case = read_colavsim_yaml(folder / f"{key}.yaml", suite="imazu-colavsim",
                                  case_id=f"imazu-{n:02d}",
                                  source=COLAVSIM_SOURCE.format(file=f"{key}.yaml"),
                                  description=a["description"], expected=a["expected"],
                                  expected_manoeuvre=a["expected_manoeuvre"])
        roles = a["roles"]
        if not isinstance(roles, list) or len(roles) != len(case.targets):
            raise CaseError(f"{where}.roles: expected {len(case.targets)} roles (one per "
                            f"target ship), got {roles!r}")
        targets = tuple(replace(t, role=r) for t, r in zip(case.targets, roles))
        out.append(replace(case, targets=targets))
    return out


def meet_time_scale(case, start_range: float | None = None) -> float:
    """The factor :class:`~colav.suites.scenario.CaseScenario` multiplies ``case``'s meet
    times by (no variation): the nearest target's hull starts at ``start_range`` [m]."""
    import numpy as np

    from colav.envs.colav_env import EnvConfig
    from colav.suites.scenario import CaseScenario

    opts = {} if start_range is None else {"start_range": start_range}
    sc = CaseScenario.of(case, **opts)
    sc.build(np.random.default_rng(0), EnvConfig())
    return float(sc.last_params["time_scale"])


def scaling_table(cases=None) -> str:
    """Markdown table of the scaled start geometry of each case (docs/suites.md): which target
    starts nearest, the common meeting time, every target's start range and the episode's step
    limit."""
    import numpy as np

    from colav.envs.colav_env import EnvConfig
    from colav.suites import case_step_limit
    from colav.suites.scenario import CaseScenario

    rows = ["| case | targets (course/k) | nearest | meet time T [s] | start ranges [m] | "
            "no-action DCPA [m] | step limit |", "|---|---|---|---|---|---|---|"]
    for c in cases if cases is not None else imazu_cases():
        sc = CaseScenario.of(c)
        sc.build(np.random.default_rng(0), EnvConfig())
        lp = sc.last_params
        ranges = [t["range"] for t in lp["targets"]]
        nearest = " = ".join(f"TS{i + 1}" for i, r in enumerate(ranges)
                             if r < min(ranges) + 0.5)
        tgt = ", ".join(f"{t.course:03.0f}/{_k(t)}" for t in c.targets)
        rows.append(f"| {c.id} | {tgt} | {nearest} | {lp['time_scale']:.1f} | "
                    + ", ".join(f"{r:.0f}" for r in ranges)
                    + f" | {lp['dcpa_no_action']:.1f} | {case_step_limit(c)} |")
    return "\n".join(rows)


def _k(t: TargetSpec) -> str:
    return f"{t.speed_ratio:g}" if t.speed_ratio is not None else f"{t.speed:g} m/s"


if __name__ == "__main__":  # pragma: no cover - documentation helper
    print(scaling_table())
