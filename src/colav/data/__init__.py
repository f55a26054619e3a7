"""Data loaders: coastline polygons, AIS reports and tracks, map projection, data locations.

Nothing is read at import time; loaders parse a file once per process and cache it.
Coastlines: © OpenStreetMap contributors (ODbL). See ``files/PROVENANCE.md``.
"""

from colav.data.ais import (AISFormatError, AISReports, AISTrack, clean_tracks, load_ais,
                            replay_ships)
from colav.data.coast import ATTRIBUTION, REGIONS, CoastRegion, load_geojson, load_region
from colav.data.frames import LocalFrame, grid_convergence, latlon_to_utm
from colav.data.locations import DataFileNotFound, data_file, data_root

__all__ = ["AISFormatError", "AISReports", "AISTrack", "clean_tracks", "load_ais", "replay_ships",
           "ATTRIBUTION", "REGIONS", "CoastRegion", "load_geojson", "load_region", "LocalFrame",
           "grid_convergence", "latlon_to_utm", "DataFileNotFound", "data_file", "data_root"]
