"""hold_course on the first 90 single-target collision-course cases of the random suite, by own
start speed: share passing within 50 m (centre distance), median closest approach."""
import numpy as np
from colav.suites import load_suite, case_env_kwargs
from colav.evaluation.batch_rollout import record_episodes
cases = [c for c in load_suite("random") if len(c.targets) == 1 and c.collision_course][:90]
by = {}
for c in cases:
    rec = record_episodes(case_env_kwargs(c), "hold_course", [0])[0]
    d = np.hypot(rec.ship_pos[:, 0, 0] - rec.own[:, 0], rec.ship_pos[:, 0, 1] - rec.own[:, 1]).min()
    by.setdefault(c.own.speed, []).append((d, rec.outcome["collision"]))
for u, v in sorted(by.items()):
    d = np.array([x[0] for x in v]); col = np.mean([x[1] for x in v])
    print(f"own {u} m/s: n={len(v)} within 50 m {np.mean(d < 50):.0%} collided {col:.0%} median {np.median(d):.0f} m")
