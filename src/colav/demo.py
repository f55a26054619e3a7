"""``colav demo``: the shipped agents through the COLREG suite and a real-world scenario, with a
self-contained Markdown report (tables, trajectory figures, training curves)."""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

from colav.agents import AGENT_DIR, available_agents
from colav.registration import scenario_names

COLREG_SCENARIOS = ",".join(scenario_names("encounter"))
"""The COLREG suite: every encounter of the registry."""


def _say(msg: str) -> None:
    print(msg, flush=True)


def traffic_line(scenario: str) -> str:
    """What the report says about a real-world scenario's traffic: synthetic in the Trondheim
    fjord areas (everything shown must say so), recorded AIS in the Göteborg replay."""
    from colav.envs.coastal import SCENARIO_CLASSES

    if getattr(SCENARIO_CLASSES.get(scenario), "synthetic_traffic", True):
        return ("**Traffic is synthetic** (modelled on public knowledge of these waters, not "
                "real AIS). Map data © OpenStreetMap contributors (ODbL).")
    return ("Traffic is **recorded AIS** (Danish Maritime Authority; "
            "src/colav/data/files/PROVENANCE.md), replayed on open water.")


IMAZU_CASES = 4
"""Imazu cases in the demo report: the first four, Imazu's single-target cases."""


def imazu_section(out: Path, policies: list[str], n_cases: int = IMAZU_CASES, seed: int = 0,
                  cases=None) -> list[str]:
    """The report's Imazu section: ``policies`` on the first ``n_cases`` Imazu cases (or on
    ``cases``), one episode each in the source geometry, through ``colav benchmark``
    (:func:`colav.evaluation.benchmark.run_benchmark`, files in ``out/imazu``)."""
    from colav.evaluation.benchmark import run_benchmark

    head = ["## Imazu cases", ""]
    if cases is None:
        from colav.suites import load_suite

        try:
            cases = load_suite("imazu")[:n_cases]
        except (ImportError, ValueError) as exc:  # the suite's loader or data missing
            return head + [f"_Skipped: the imazu suite cannot be loaded ({exc})._", ""]
    suite = cases[0].suite if cases else "imazu"
    res = run_benchmark(policies, {suite: tuple(cases)}, episodes=1, seed=seed, jobs=1,
                        out=out / "imazu", exact=True, progress=False)
    lines = head + [
        f"The first {len(cases)} cases of Imazu's (1987) encounter set in their source "
        "geometry, one episode each (`colav benchmark --suite imazu --exact`; the full suite "
        "and its leaderboard: docs/benchmark.md). Minimum separation: hull to hull.", "",
        "| case | expected | policy | outcome | min separation [m] | COLREG score | "
        "compliant |", "|---|---|---|---|---|---|---|"]
    for c in res.cases:
        end = ("collision" if c["collision"] else "goal" if c["success"]
               else "time limit" if c["timeout"] else "ended")
        sep, score = c["min_separation_mean"], c["mean_score"]
        lines.append(f"| {c['case']} | {c['expected_manoeuvre']} | {c['policy']} | {end} | "
                     f"{'–' if sep is None else f'{sep:.0f}'} | "
                     f"{'–' if score is None else f'{score:.2f}'} | "
                     f"{'yes' if c['compliance'] else 'no'} |")
    lines.append("")
    for f in res.files["figures"]:
        lines += [f"![Imazu cases]({Path(f).relative_to(out).as_posix()})", ""]
    return lines


def run_demo(out_dir="colav-demo", episodes: int = 10, real_scenario: str = "trondheim",
             real_episodes: int = 3, agents: list[str] | None = None, seed: int = 0,
             baseline: bool = True, imazu_cases: int = IMAZU_CASES) -> Path:
    """Run the demo and return the path of ``report.md`` (``imazu_cases``: how many Imazu
    cases its Imazu section runs, 0 for none)."""
    from colav.evaluation.colreg_harness import markdown_table, run_colreg_tests
    from colav.evaluation.evaluate import evaluate
    from colav.plotting.training_curves import write_training_figures

    out = Path(out_dir).resolve()
    out.mkdir(parents=True, exist_ok=True)
    agents = list(agents) if agents else available_agents()
    # Baselines without collision avoidance: hold_course follows the straight encounter path,
    # los-path is the LOS path follower (150 m look-ahead) on coastal paths.
    colreg_policies = list(agents) + (["hold_course"] if baseline else [])
    real_policies = list(agents) + (["los-path"] if baseline else [])
    if not agents:
        _say("note: this colav build ships no trained agents; running the LOS baseline only")
    imazu_policies = (list(agents[:1]) + (["hold_course"] if baseline else [])
                      if imazu_cases > 0 else [])
    n_stages = (len(colreg_policies) + len(real_policies) + len(agents)
                + (1 if imazu_policies else 0))
    stage = 0
    t0 = time.perf_counter()
    lines = ["# colav demo report", "",
             f"Generated {time.strftime('%Y-%m-%d %H:%M:%S')} by `colav demo` "
             f"({episodes} episodes per COLREG scenario, {real_episodes} in "
             f"{real_scenario}, seeds from {seed}). Deterministic policies.", ""]

    if agents:
        lines += ["## Shipped agents", "",
                  "Each agent was trained in stages (a warm-started stage continues from the "
                  "actor of the one before it, docs/agents.md); the last row of an agent is "
                  "its shipped policy.", "",
                  "| agent | stage | reward | env | steps | wall time | command |",
                  "|---|---|---|---|---|---|---|"]
        for a in agents:
            meta = json.loads((AGENT_DIR / a / "agent.json").read_text())
            stages = list(meta.get("previous_stages", [])) + [meta]
            for k, st in enumerate(stages, 1):
                tr = st.get("training", {})
                lines.append(f"| {a} | {k}/{len(stages)} | {st.get('reward', '?')} | "
                             f"{st.get('env_id', '?')} | {tr.get('steps', '?')} | "
                             f"{tr.get('wall_time_h', '?')} h | `{st.get('command', '?')}` |")
        lines.append("")

    lines += ["## COLREG suite", "",
              "Thesis criterion: no collision, target kept on the port side in head-on, astern "
              "passing in crossings (the own ship gives way in every situation). COLREG scores: "
              "the objective judge (docs/colregs.md, preset `colav`: latch at 3 km before "
              "anyone manoeuvres, rule-7 risk gate, tau 0.75 calibrated on an expert-labelled "
              "case library); crossing from port and being overtaken make the own ship "
              "stand-on under rule 17, which forbids course and speed changes until the "
              "give-way vessel can be seen to fail.", ""]
    for pol in colreg_policies:
        stage += 1
        _say(f"[{stage}/{n_stages}] COLREG suite, {pol}: "
             f"{len(COLREG_SCENARIOS.split(','))} scenarios x {episodes} episodes")
        res = run_colreg_tests(pol, scenarios=COLREG_SCENARIOS, episodes=episodes, seed=seed,
                               out_dir=out / "colreg" / pol, figures=True)
        lines += [f"### {pol}", "", markdown_table(res.table, "colav"), ""]
        fig = out / "colreg" / pol / "fig_encounters.png"
        if fig.exists():
            lines += [f"![{pol} COLREG encounters]({fig.relative_to(out)})", ""]

    if imazu_policies:
        stage += 1
        _say(f"[{stage}/{n_stages}] Imazu cases, {', '.join(imazu_policies)}: "
             f"{imazu_cases} cases x 1 episode")
        lines += imazu_section(out, imazu_policies, n_cases=imazu_cases, seed=seed)

    lines += [f"## Real-world scenario: {real_scenario}", "", traffic_line(real_scenario), "",
              "| policy | episodes | success | collision | grounding | mean progress |",
              "|---|---|---|---|---|---|"]
    figs = []
    for pol in real_policies:
        stage += 1
        _say(f"[{stage}/{n_stages}] {real_scenario}, {pol}: {real_episodes} episodes")
        s = evaluate(pol, scenario=real_scenario, episodes=real_episodes,
                     out_dir=out / "real" / pol, seed=seed, figures=True)
        lines.append(f"| {pol} | {s['episodes']} | {100 * s['success_rate']:.0f} % | "
                     f"{100 * s['collision_rate']:.0f} % | {100 * s['grounding_rate']:.0f} % | "
                     f"{s['mean_progress']:.2f} |")
        figs += [(pol, Path(f)) for f in s["figures"][:1]]
    lines.append("")
    for pol, f in figs:
        lines += [f"![{pol} in {real_scenario}]({f.relative_to(out)})", ""]

    if agents:
        lines += ["## Training curves of the shipped agents", ""]
        for a in agents:
            stage += 1
            _say(f"[{stage}/{n_stages}] training curves, {a}")
            paths = write_training_figures(AGENT_DIR / a, out / "training" / a)
            lines += [f"### {a}", ""] + [f"![{a} {p.stem}]({p.relative_to(out)})"
                                          for p in paths] + [""]
    lines += [f"_Demo wall time {time.perf_counter() - t0:.0f} s._", ""]
    report = out / "report.md"
    report.write_text("\n".join(lines), encoding="utf-8")
    return report


def main_cli(args) -> int:
    report = run_demo(args.out, episodes=100 if args.full else args.episodes,
                      real_scenario=args.scenario, real_episodes=args.real_episodes,
                      seed=args.seed, imazu_cases=args.imazu_cases)
    _say(f"report written to {report}")
    return 0


if __name__ == "__main__":  # ``python -m colav.demo [options]`` = ``colav demo [options]``
    from colav.cli import main

    sys.exit(main(["demo", *sys.argv[1:]]))
