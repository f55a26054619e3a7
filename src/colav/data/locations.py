"""Where colav's data files live: package data, or a user directory set by ``COLAV_DATA_DIR``.

Nothing here runs at import time, and no path is relative to the current working directory.

* :func:`data_root` is ``$COLAV_DATA_DIR`` when that variable is set (the directory must exist),
  else the ``files/`` directory shipped inside :mod:`colav.data`.
* :func:`data_file` resolves one file name under the root and raises :class:`DataFileNotFound`
  (a ``FileNotFoundError``) that names the path searched, the variable and what to do.
"""

from __future__ import annotations

import os
from pathlib import Path

ENV_VAR = "COLAV_DATA_DIR"
"""Environment variable that overrides the package data directory."""

PACKAGE_FILES = Path(__file__).resolve().parent / "files"
"""The data files shipped with colav (absolute)."""


class DataFileNotFound(FileNotFoundError):
    """A colav data file is missing; the message says where it was looked for."""


def data_root() -> Path:
    """The directory data files are read from (absolute)."""
    env = os.environ.get(ENV_VAR)
    if env:
        root = Path(env).expanduser().resolve()
        if not root.is_dir():
            raise DataFileNotFound(
                f"{ENV_VAR}={env!r} is set but {root} is not a directory; unset it to use the "
                f"files shipped with colav ({PACKAGE_FILES}) or point it at a data directory")
        return root
    return PACKAGE_FILES


def data_file(name: str) -> Path:
    """Absolute path of data file ``name``; a clear :class:`DataFileNotFound` if it is missing."""
    root = data_root()
    path = root / name
    if not path.is_file():
        where = (f"the directory in {ENV_VAR} ({root})" if os.environ.get(ENV_VAR)
                 else f"colav's package data ({root})")
        raise DataFileNotFound(
            f"colav data file {name!r} not found in {where}. Reinstall colav (the file ships "
            f"with the package), or copy it there, or set {ENV_VAR} to a directory holding it.")
    return path
