"""Path-following guidance features (thesis §2.2.1, §3.3.1.1)."""

from colav.guidance.path_following import NavFeatures, navigate

__all__ = ["NavFeatures", "navigate"]
