"""Read-only 2-D views of :class:`~colav.world.snapshot.WorldSnapshot` objects.

* :mod:`colav.rendering.renderer2d` -- :class:`Renderer2D`: the live pygame window
  (``render_mode="human"``) and fixed-size RGB frames (``"rgb_array"``, shape
  :data:`FRAME_SHAPE`, dtype uint8).
* :mod:`colav.rendering.style` -- the colour palette shared with the figures.

pygame is imported only when a renderer is created (the ``[render]`` extra); without it,
:func:`require_pygame` raises :class:`MissingRenderExtra`, whose message names the install
command. Importing this package needs nothing optional.
"""

from colav.rendering.renderer2d import (
    FRAME_HEIGHT,
    FRAME_SHAPE,
    FRAME_WIDTH,
    INSTALL_HINT,
    MissingRenderExtra,
    Renderer2D,
    require_pygame,
)

__all__ = ["FRAME_HEIGHT", "FRAME_SHAPE", "FRAME_WIDTH", "INSTALL_HINT", "MissingRenderExtra",
           "Renderer2D", "require_pygame"]
