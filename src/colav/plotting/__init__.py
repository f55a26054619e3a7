"""Figures (matplotlib, imported lazily inside the plotting functions; the core does not need it).

* :mod:`colav.plotting.trajectories` -- every episode figure (maps, encounter snippets, the
  ``colav colreg-test`` and ``colav judge`` encounter panels), drawn from EpisodeRecords.
* :mod:`colav.plotting.video` -- episode videos (``colav replay --video``).
* :mod:`colav.plotting.training_curves` -- training curves from monitor logs.
* :mod:`colav.plotting.reward_figures` -- the thesis reward figures (Fig. 3.4.1b-3.5.5);
  ``write_all(out_dir)`` writes them all as PNG (``colav plot rewards``).
"""
