"""Figures (matplotlib, imported lazily inside the plotting functions; the core does not need it).

* :mod:`colav.plotting.reward_figures` -- the thesis reward figures (Fig. 3.4.1b-3.5.5);
  ``write_all(out_dir)`` writes them all as PNG (``colav plot rewards``).
"""
