r"""The ``dnv`` suite: DNV's 55-situation baseline encounter set, scaled for the colav own ship.

Source
    Pedersen, Vasanthan, Karolius, Engelhardtsen, Houweling, Jørgensen (DNV), "Generating
    Structured Set of Encounters for Verifying Automated Collision and Grounding Avoidance
    Systems", ICMASS 2023; generator ``trafficgen`` (https://github.com/dnv-opensource/
    ship-traffic-generator, MIT). The 55 situations are every multiset of one to three
    encounters drawn from head-on, crossing give-way, crossing stand-on, overtaking give-way and
    overtaking stand-on (5 + 15 + 35), each given by the relative bearing ``beta``, the speed
    ratio ``relativeSpeed`` and the ``vectorTime`` until the target reaches the own ship's
    future position (``data/baseline_situations_input``).

Shipped data (``colav/suites/data/dnv``)
    ``traffic_situation_NN.json``: trafficgen 0.9.1's output for the 55 inputs, generated once
    offline by :func:`regenerate` (``python -m colav.suites.dnv --regenerate DIR``, the
    ``suites`` extra) with Python's ``random`` seeded by :data:`SEED` (trafficgen draws the
    target ship type unseeded; seeded, two runs are byte-identical).
    ``trafficgen_input.json``: the 59 input files of DNV's repository (55 situations, own ship,
    three target ships) verbatim, keyed by their repository paths. Licence and attribution in
    ``LICENSE`` and ``README.md`` next to them.

Scaling for the colav own ship (CyberShip II x10, 12.55 m, 10 m/s, 1.5 km sensor)
    DNV's own ship sails at 10 kn and meets 50-178 m targets 10-30 min ahead at 0.4-8.3 NM.
    Each situation is read in the flat-Earth frame trafficgen built it in
    (:mod:`colav.suites.maritime_schema`), each velocity taken as its leg's length over
    trafficgen's ``situationLength`` (30 min: the second waypoint is where the ship is then;
    the rounded ``sog`` agrees within 0.05 kn). Each target becomes a ``meet_time`` target of
    :class:`~colav.suites.scenario.CaseScenario` that keeps the generated geometry exactly, up
    to one scale: with ``r0`` the target's start relative to the own ship, ``v_rel`` the
    relative velocity and ``n`` the unit normal to starboard of the target's track,
    ``r0 = -v_rel t_m + delta n`` gives its ``meet_time = t_m`` (the TCPA when the DCPA is 0)
    and its offset ``delta``; ``course`` and ``speed_ratio = |v_target| / |v_own|`` are kept,
    so every bearing, aspect and speed ratio of the source is kept. CaseScenario then sails the
    own ship at 10 m/s and scales all meet times of the situation by one factor so that the
    nearest target hull starts just outside the sensor (1550 m + its half-diagonal); the
    offsets are stored already scaled by the same factor (``s`` = 10 m/s over DNV's own speed,
    times that time factor), which makes the colav scene similar to DNV's. Hulls keep their
    generated length and width (a 50 m cargo ship stays 50 m; see docs/interop.md).

Roles and expected behaviour
    Input ``desiredEncounterType`` -> :mod:`colav.colregs.encounters` name: head-on ->
    ``head_on``, crossing-give-way -> ``crossing_give_way``, crossing-stand-on ->
    ``crossing_stand_on``, overtaking-give-way -> ``overtaking``, overtaking-stand-on ->
    ``overtaken``. ``expected_manoeuvre``: ``"starboard"`` when any target is head-on or a
    crossing give-way (Rules 14, 15/16); else ``"either"`` when the own ship overtakes any
    target (Rule 13: either side); else (only stand-on roles) ``"stand-on"`` (Rule 17).
    ``collision_course``: every target's no-action DCPA after scaling is below one own hull
    length (12.55 m); otherwise False with the targets named in ``params``.
"""

from __future__ import annotations

import argparse
import json
import math
import random
import sys
import tempfile
from pathlib import Path

import numpy as np

from colav.suites.cases import Case, CaseError, OwnSpec, TargetSpec
from colav.suites.maritime_schema import FlatEarth, load_json, read_traffic_situation

DNV_DIR = Path(__file__).parent / "data" / "dnv"
"""The shipped DNV files."""
INPUT_BUNDLE = DNV_DIR / "trafficgen_input.json"
"""The 59 trafficgen input files, verbatim, in one JSON file."""
TRAFFICGEN_VERSION = "0.9.1"
"""The trafficgen release that generated the shipped situations."""
SEED = 2023
"""``random.seed`` before generation (the ICMASS paper's year; any fixed value would do)."""
SITUATION_LENGTH = 1800.0
"""trafficgen's ``situationLength`` (30 min): a generated leg ends where its ship is after this
time [s]. Source: trafficgen 0.9.1 ``settings/encounter_settings.json``."""
SOURCE = ("DNV ship-traffic-generator (trafficgen 0.9.1, MIT, https://github.com/"
          "dnv-opensource/ship-traffic-generator), baseline situations; Pedersen et al., "
          "ICMASS 2023")

ROLES = {"head-on": "head_on", "crossing-give-way": "crossing_give_way",
         "crossing-stand-on": "crossing_stand_on", "overtaking-give-way": "overtaking",
         "overtaking-stand-on": "overtaken"}
"""trafficgen ``desiredEncounterType`` -> :mod:`colav.colregs.encounters` situation."""

_DUTY = {"head_on": "alter to starboard, pass port to port (Rule 14)",
         "crossing_give_way": "give way, starboard turn or slow down, pass astern (Rules 15/16)",
         "crossing_stand_on": "stand on (Rule 17)",
         "overtaking": "keep clear of the ship overtaken, either side (Rule 13)",
         "overtaken": "stand on while being overtaken (Rules 13/17)"}

_EXTRA = 'pip install -e ".[suites]"'


def expected_manoeuvre(roles) -> str:
    """The compliant first action of a situation from its targets' roles (module docstring)."""
    roles = set(roles)
    if roles & {"head_on", "crossing_give_way"}:
        return "starboard"
    if "overtaking" in roles:
        return "either"
    return "stand-on"


def input_files() -> dict:
    """The bundled trafficgen input files: ``{repository path: parsed JSON}``."""
    data, _, _ = load_json(INPUT_BUNDLE)
    files = data.get("files")
    if not isinstance(files, dict) or not files:
        raise CaseError(f"{INPUT_BUNDLE}: 'files' must be an object of input files")
    return files


def situation_inputs() -> list[tuple[str, dict]]:
    """``(path, input)`` of the 55 situations in trafficgen's reading order (sorted names)."""
    files = input_files()
    return sorted((p, d) for p, d in files.items()
                  if p.startswith("data/baseline_situations_input/"))


def bundle_inputs(repo_dir, out=INPUT_BUNDLE, commit: str = "") -> Path:
    """Collect the input files of a ship-traffic-generator checkout into ``out`` (how the
    shipped bundle was made: ``data/baseline_situations_input``, ``data/own_ship``,
    ``data/target_ships``)."""
    root = Path(repo_dir)
    files = {}
    for sub in ("baseline_situations_input", "own_ship", "target_ships"):
        for f in sorted((root / "data" / sub).glob("*.json")):
            files[f"data/{sub}/{f.name}"] = json.loads(f.read_text(encoding="utf-8"))
    doc = {"source": "https://github.com/dnv-opensource/ship-traffic-generator",
           "commit": commit, "licence": "MIT, Copyright (c) 2025 DNV (see LICENSE)",
           "files": files}
    Path(out).write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
    return Path(out)


def regenerate(out_dir, seed: int = SEED) -> list[Path]:
    """Generate the 55 situations with trafficgen into ``out_dir`` (needs the ``suites``
    extra); returns the written files. Same seed and trafficgen version -> the same bytes."""
    try:
        from importlib.metadata import version

        from trafficgen.ship_traffic_generator import generate_traffic_situations
        from trafficgen.write_traffic_situation_to_file import (
            write_traffic_situations_to_json_file,
        )
    except ImportError as e:
        raise ImportError(f"regenerating the DNV situations needs trafficgen: {_EXTRA} "
                          f"({e})") from None
    import trafficgen

    have = version("trafficgen")
    if have != TRAFFICGEN_VERSION:
        import warnings

        warnings.warn(f"trafficgen {have} installed; the shipped files are from "
                      f"{TRAFFICGEN_VERSION}, output may differ", stacklevel=2)
    settings = Path(trafficgen.__file__).parent / "settings" / "encounter_settings.json"
    out = Path(out_dir)
    with tempfile.TemporaryDirectory() as tmp:
        for rel, doc in input_files().items():
            p = Path(tmp) / rel
            p.parent.mkdir(parents=True, exist_ok=True)
            p.write_text(json.dumps(doc, indent=4), encoding="utf-8")
        data = Path(tmp) / "data"
        random.seed(seed)
        situations = generate_traffic_situations(
            situations_data=data / "baseline_situations_input",
            own_ship_data=data / "own_ship" / "own_ship.json",
            target_ships_data=data / "target_ships", settings_data=settings)
    write_traffic_situations_to_json_file(situations, out)
    return sorted(out.glob("traffic_situation_*.json"))


def situation_files() -> list[Path]:
    """The shipped generated situations, in order."""
    return sorted(DNV_DIR.glob("traffic_situation_*.json"))


def _leg_velocity(frame: FlatEarth, ship: dict, where: str) -> tuple[np.ndarray, np.ndarray]:
    """Start and velocity of a generated ship from its first leg over SITUATION_LENGTH."""
    wps = ship.get("waypoints") or []
    if len(wps) < 2:
        raise CaseError(f"{where}.waypoints: a generated ship has two waypoints")
    a = np.array(frame.to_local(wps[0]["position"]["lat"], wps[0]["position"]["lon"]))
    b = np.array(frame.to_local(wps[1]["position"]["lat"], wps[1]["position"]["lon"]))
    v = (b - a) / SITUATION_LENGTH
    sog = (wps[1].get("leg") or {}).get("sog")
    if sog is not None and abs(np.hypot(*v) / (1852.0 / 3600.0) - sog) > 0.06:
        raise CaseError(f"{where}.waypoints[1].leg.sog: {sog} kn disagrees with the leg "
                        f"({np.hypot(*v) / (1852.0 / 3600.0):.3f} kn over 30 min)")
    return a, v


def situation_case(path, spec: dict, input_name: str = "") -> Case:
    """The colav case of one generated situation ``path`` with its trafficgen ``spec``."""
    from colav.dynamics.cybership2 import VesselModel
    from colav.envs.colav_env import EnvConfig
    from colav.suites.scenario import CaseConfig

    path = Path(path)
    raw = read_traffic_situation(path, suite="dnv")  # schema check, positions, dimensions
    doc, where, _ = load_json(path)
    frame = FlatEarth(raw.params["origin"]["lat"], raw.params["origin"]["lon"])
    encounters = spec.get("encounters") or []
    if len(encounters) != len(raw.targets) or spec.get("title") != doc.get("title"):
        raise CaseError(f"{where}: {len(raw.targets)} targets / title {doc.get('title')!r} do "
                        f"not match the input {input_name} ({len(encounters)} encounters, "
                        f"{spec.get('title')!r})")
    p_own, v_own = _leg_velocity(frame, doc["ownShip"], f"{where}: ownShip")
    u_dnv = float(np.hypot(*v_own))
    cfg = EnvConfig()
    U = VesselModel(cfg.vessel).top_speed
    hull = cfg.vessel.hull_length
    start_range = CaseConfig().start_range
    s = U / u_dnv
    rows = []
    for i, (t, enc) in enumerate(zip(raw.targets, encounters)):
        p, v = _leg_velocity(frame, doc["targetShips"][i], f"{where}: targetShips[{i}]")
        r0 = p - p_own
        vr = v - v_own
        tcpa = -float(r0 @ vr) / float(vr @ vr)
        dcpa = float(np.hypot(*(r0 + vr * tcpa)))
        psi = math.atan2(v[1], v[0])
        n = np.array([-math.sin(psi), math.cos(psi)])
        t_m, delta = np.linalg.solve(np.column_stack([-vr, n]), r0)
        if not t_m > 0:
            raise CaseError(f"{where}: targetShips[{i}]: not approaching (meet time {t_m:g} s)")
        bearing = math.degrees(math.atan2(r0[1], r0[0]) - math.radians(raw.own.course))
        rows.append({"t": t, "enc": enc, "psi": psi, "k": float(np.hypot(*v)) / u_dnv,
                     "t_m": float(t_m), "delta": float(delta), "tcpa": tcpa, "dcpa": dcpa,
                     "range": float(np.hypot(*r0)), "bearing": (bearing + 180.0) % 360.0 - 180.0,
                     "rel_speed": float(np.hypot(*vr))})
    # CaseScenario's time factor at its defaults (the nearest hull starts at start_range)
    scale = max((start_range + 0.5 * math.hypot(r["t"].length, r["t"].beam))
                / (s * r["rel_speed"] * r["t_m"]) for r in rows)
    targets, per, far = [], [], []
    for i, r in enumerate(rows):
        role = ROLES.get(r["enc"].get("desiredEncounterType"))
        if role is None:
            raise CaseError(f"{input_name}: encounters[{i}].desiredEncounterType: "
                            f"{r['enc'].get('desiredEncounterType')!r} is not one of "
                            f"{', '.join(ROLES)}")
        targets.append(TargetSpec(
            course=math.degrees(r["psi"]) % 360.0, speed_ratio=r["k"], meet_time=r["t_m"],
            cpa_offset=r["delta"] * s * scale, length=r["t"].length, beam=r["t"].beam,
            name=r["t"].name, role=role))
        dcpa_scaled = r["dcpa"] * s * scale
        if not dcpa_scaled < hull:
            far.append(i)
        st = raw.params["targets"][i]["static"]
        per.append({"encounter": r["enc"], "ship_type": st.get("shipType"),
                    "bearing": r["bearing"], "range_m": r["range"], "speed_ratio": r["k"],
                    "tcpa_s": r["tcpa"], "dcpa_m": r["dcpa"], "meet_time_s": r["t_m"],
                    "offset_m": r["delta"], "dcpa_scaled_m": dcpa_scaled,
                    "range_scaled_m": r["range"] * s * scale})
    roles = [t.role for t in targets]
    num = path.stem.rsplit("_", 1)[-1]
    params = {"input": input_name, "title": doc.get("title"),
              "trafficgenVersion": doc.get("trafficgenVersion"), "seed": SEED,
              "own_sog_dnv_ms": u_dnv, "speed_factor": s, "time_scale": scale,
              "length_scale": s * scale, "targets": per}
    if far:
        params["not_collision_course"] = (
            f"targets {far}: no-action DCPA after scaling "
            + ", ".join(f"{per[i]['dcpa_scaled_m']:.1f}" for i in far) + f" m >= {hull} m")
    duties = "; ".join(f"{t.name} ({t.role}): {_DUTY[t.role]}" for t in targets)
    case = Case(
        suite="dnv", id=f"dnv-{num}", source=f"{SOURCE}; {input_name}, seed {SEED}",
        description=f"{doc.get('title')}: {doc.get('description', '')}".strip(),
        expected=duties, expected_manoeuvre=expected_manoeuvre(roles),
        collision_course=not far, own=OwnSpec(course=raw.own.course),
        targets=tuple(targets), params=params)
    return case


def dnv_cases() -> list[Case]:
    """The 55 DNV baseline situations as colav cases (module docstring)."""
    files = situation_files()
    inputs = situation_inputs()
    if len(files) != len(inputs):
        raise CaseError(f"{DNV_DIR}: {len(files)} generated situations for {len(inputs)} "
                        "inputs")
    return [situation_case(f, spec, name) for f, (name, spec) in zip(files, inputs)]


def _summary() -> str:
    rows = ["case  n  manoeuvre  coll  targets (role, bearing deg, k, tcpa min, dcpa m -> "
            "scaled m)"]
    for c in dnv_cases():
        t = "; ".join(f"{s.role} {p['bearing']:+.1f} {p['speed_ratio']:.2f} "
                      f"{p['tcpa_s'] / 60:.1f} {p['dcpa_m']:.2f}->{p['dcpa_scaled_m']:.2f}"
                      for s, p in zip(c.targets, c.params["targets"]))
        rows.append(f"{c.id} {len(c.targets)} {c.expected_manoeuvre:9s} "
                    f"{'yes' if c.collision_course else 'no ':3s} {t}")
    return "\n".join(rows)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m colav.suites.dnv", description=__doc__.split(
        "\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--regenerate", metavar="DIR", help="generate the 55 situations into DIR "
                    f"(needs trafficgen {TRAFFICGEN_VERSION}: {_EXTRA})")
    ap.add_argument("--seed", type=int, default=SEED, help=f"random.seed (default {SEED})")
    ap.add_argument("--check", action="store_true", help="with --regenerate: compare DIR with "
                    "the shipped files byte for byte")
    ap.add_argument("--summary", action="store_true", help="print the 55 cases")
    a = ap.parse_args(argv)
    if a.regenerate:
        files = regenerate(a.regenerate, a.seed)
        print(f"wrote {len(files)} situations to {a.regenerate}")
        if a.check:
            shipped = {f.name: f.read_bytes() for f in situation_files()}
            new = {f.name: f.read_bytes() for f in files}
            diff = sorted(n for n in shipped.keys() | new.keys() if shipped.get(n) != new.get(n))
            if diff:
                print(f"differ from the shipped files: {', '.join(diff)}")
                return 1
            print("identical to the shipped files")
    if a.summary:
        print(_summary())
    if not (a.regenerate or a.summary):
        ap.print_help()
    return 0


if __name__ == "__main__":
    sys.exit(main())
