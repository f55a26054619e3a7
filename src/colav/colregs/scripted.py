"""Old import path of the scripted manoeuvres: they live in :mod:`colav.policies.scripted`.

Re-exported here so that ``from colav.colregs.scripted import make_scripted`` keeps working; the
judge itself (the rest of :mod:`colav.colregs`) does not use them.
"""

from colav.policies.scripted import SCRIPTED_POLICIES, TurnAndReturn, make_scripted

__all__ = ["SCRIPTED_POLICIES", "TurnAndReturn", "make_scripted"]
