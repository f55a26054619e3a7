"""Coastline (land) polygons of the shipped regions and of user GeoJSON files.

Shipped regions (OpenStreetMap land polygons, © OpenStreetMap contributors, ODbL 1.0; see
``files/PROVENANCE.md``): ``froan``, ``agdenes``, ``trondheim`` (UTM 33N, each a thesis window
plus 5 km). The file is parsed once per process (:func:`load_region` is cached); a scenario reset
reuses the same :class:`~colav.world.obstacles.StaticPolygons` object (spatial index included).

Frame of a region: x north, y east [m] from the region's south-west corner ``(E_min, N_min)``.
"""

from __future__ import annotations

import functools
import math
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import shapely

from colav.data.frames import LocalFrame
from colav.data.locations import data_file

COAST_FILE = "coast_trondheimsfjord_windows.npz"
"""The shipped coast file (a subset of ``coast_regions.npz``, see PROVENANCE)."""
REGIONS = ("froan", "agdenes", "trondheim")
"""Names of the shipped regions."""
ATTRIBUTION = "© OpenStreetMap contributors (ODbL)"
"""Attribution that every map figure or video must carry."""


@dataclass(frozen=True, eq=False)
class CoastRegion:
    """Land polygons of one region in its local frame."""

    name: str
    frame: LocalFrame
    size: tuple[float, float]
    """Extent (north, east) [m] of the region rectangle from its SW corner."""
    polygons: tuple = field(repr=False)
    """Land as shapely Polygons in the local frame."""

    @functools.cached_property
    def land(self):
        """The land as :class:`~colav.world.obstacles.StaticPolygons` (built once)."""
        from colav.world.obstacles import StaticPolygons

        return StaticPolygons(self.polygons)

    @functools.cached_property
    def union(self) -> shapely.Geometry:
        """All land as one (multi)polygon (for clearance queries)."""
        return shapely.union_all(np.array(self.polygons, dtype=object))

    def clearance(self, xy) -> np.ndarray:
        """Distance [m] from points ``(n, 2)`` to land (0 on land)."""
        pts = shapely.points(np.asarray(xy, float).reshape(-1, 2))
        tree = self.land.poly_tree
        if tree is None:
            return np.full(len(pts), np.inf)
        idx, dist = tree.query_nearest(pts, return_distance=True, all_matches=False)
        out = np.full(len(pts), np.inf)
        out[idx[0]] = dist
        return out

    def to_local(self, lat, lon) -> np.ndarray:
        return self.frame.from_latlon(lat, lon)


def _rings_to_polygons(xy_en, ring_start, ring_poly, ring_is_hole):
    xy = np.asarray(xy_en, float)[:, ::-1]  # (E, N) -> (x north, y east)
    ends = list(ring_start[1:]) + [len(xy)]
    shells: dict[int, np.ndarray] = {}
    holes: dict[int, list] = {}
    for k, (a, b) in enumerate(zip(ring_start, ends)):
        ring = xy[a:b]
        p = int(ring_poly[k])
        if ring_is_hole[k]:
            holes.setdefault(p, []).append(ring)
        else:
            shells[p] = ring
    return tuple(shapely.Polygon(shells[p], holes.get(p)) for p in sorted(shells))


@functools.lru_cache(maxsize=None)
def load_region(name: str) -> CoastRegion:
    """The shipped region ``name`` (parsed once per process, then cached)."""
    if name not in REGIONS:
        raise ValueError(f"unknown coast region {name!r}; shipped regions: {list(REGIONS)}")
    path = data_file(COAST_FILE)
    with np.load(path, allow_pickle=False) as z:
        key = f"{name}__xy"
        if key not in z.files:
            raise ValueError(f"{path}: region {name!r} missing (keys {sorted(z.files)[:6]}...)")
        xy = z[f"{name}__xy"]
        polys = _rings_to_polygons(xy, z[f"{name}__ring_start"], z[f"{name}__ring_poly"],
                                   z[f"{name}__ring_is_hole"])
        e0, n0 = (float(v) for v in z[f"{name}__origin"])
        w, h = (float(v) for v in z[f"{name}__size"])
        epsg = int(z[f"{name}__epsg"])
    frame = LocalFrame(zone=epsg % 100, e0=e0, n0=n0, south=epsg // 100 == 327)
    return CoastRegion(name=name, frame=frame, size=(h, w), polygons=polys)


def load_geojson(path, frame: LocalFrame | None = None) -> tuple[list, LocalFrame]:
    """Land polygons of a GeoJSON file (EPSG:4326 lon/lat) in a local frame.

    Returns ``(polygons, frame)``; without ``frame`` one is centred on the data. Polygon and
    MultiPolygon features are read; other geometry types raise. Errors name the file and feature.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"GeoJSON file not found: {path}")
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(f"{path}: not valid GeoJSON: {exc}") from exc
    feats = doc.get("features") if isinstance(doc, dict) else None
    if feats is None:
        raise ValueError(f"{path}: expected a FeatureCollection with 'features'")
    rings = []  # (feature index, [shell, *holes]) in lon/lat
    for i, f in enumerate(feats):
        g = (f or {}).get("geometry") or {}
        kind, coords = g.get("type"), g.get("coordinates")
        if kind == "Polygon":
            parts = [coords]
        elif kind == "MultiPolygon":
            parts = coords
        else:
            raise ValueError(f"{path}: feature {i}: geometry type {kind!r}, expected Polygon "
                             f"or MultiPolygon")
        for part in parts:
            try:
                arrs = [np.asarray(r, float)[:, :2] for r in part]
            except (TypeError, ValueError, IndexError) as exc:
                raise ValueError(f"{path}: feature {i}: bad coordinates ({exc})") from exc
            rings.append((i, arrs))
    if frame is None:
        allpts = np.concatenate([r[0] for _, r in rings]) if rings else np.zeros((1, 2))
        frame = LocalFrame.around(allpts[:, 1], allpts[:, 0])
    polys = []
    for i, arrs in rings:
        local = [frame.from_latlon(r[:, 1], r[:, 0]) for r in arrs]
        p = shapely.Polygon(local[0], local[1:])
        if not p.is_valid:
            p = shapely.make_valid(p)
        polys.extend(g for g in getattr(p, "geoms", [p]) if g.geom_type == "Polygon")
    return polys, frame


def segment_clear(region: CoastRegion, a, b, clearance: float) -> bool:
    """Whether the straight segment a-b stays at least ``clearance`` [m] from land."""
    tree = region.land.poly_tree
    if tree is None:
        return True
    line = shapely.linestrings([tuple(a), tuple(b)])
    return len(tree.query(line, predicate="dwithin", distance=clearance)) == 0


def polyline_clearance(region: CoastRegion, xy) -> float:
    """Smallest distance [m] from the polyline ``xy`` (n, 2) to land."""
    tree = region.land.poly_tree
    line = shapely.linestrings(np.asarray(xy, float))
    if tree is None:
        return float("inf")
    idx = tree.query(line, predicate="dwithin", distance=5000.0)
    if len(idx) == 0:
        return float("inf")
    return float(np.min(shapely.distance(line, np.asarray(region.polygons, dtype=object)[idx])))


def water_route(region: CoastRegion, start, goal, clearance: float, cell: float = 20.0,
                margin: float = 2000.0, keep_off: float | None = None) -> np.ndarray:
    """Shortest water route from ``start`` to ``goal`` keeping ``clearance`` [m] from land.

    Dijkstra on a raster (``cell`` [m]) of the box around both points plus ``margin``; cells
    nearer than ``keep_off`` (default ``3 clearance``) to land cost more, so routes keep to the
    middle of channels. The raster route is then shortened by string pulling; every kept leg is
    checked exactly against the polygons. Returns waypoints ``(m, 2)``, start and goal included.
    An end point closer than ``clearance`` to land is moved to the nearest free raster cell
    (a quay becomes the water just off it). Raises ``ValueError`` when no route exists.
    """
    from scipy import ndimage
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    start, goal = np.asarray(start, float), np.asarray(goal, float)
    keep_off = 3.0 * clearance if keep_off is None else keep_off
    lo = np.minimum(start, goal) - margin
    hi = np.maximum(start, goal) + margin
    nx, ny = (np.ceil((hi - lo) / cell).astype(int) + 1)
    gx, gy = lo[0] + cell * np.arange(nx), lo[1] + cell * np.arange(ny)
    X, Y = np.meshgrid(gx, gy, indexing="ij")
    pts = shapely.points(np.column_stack([X.ravel(), Y.ravel()]))
    land = np.zeros(nx * ny, bool)
    tree = region.land.poly_tree
    if tree is not None:
        # a cell is land when land lies within its circumradius (small islets are not missed)
        land[tree.query(pts, predicate="dwithin", distance=0.71 * cell)[0]] = True
    land = land.reshape(nx, ny)
    dist = ndimage.distance_transform_edt(~land) * cell
    free = dist >= clearance
    weight = 1.0 + 2.0 * np.clip((keep_off - dist) / max(keep_off, 1e-9), 0.0, 1.0)
    ids = np.arange(nx * ny).reshape(nx, ny)
    rows, cols, vals = [], [], []
    for di, dj in ((1, 0), (0, 1), (1, 1), (1, -1)):
        a = ids[max(0, -di):nx - max(0, di), max(0, -dj):ny - max(0, dj)]
        b = ids[max(0, di):nx + min(0, di) or None, max(0, dj):ny + min(0, dj) or None]
        fa = free.ravel()[a.ravel()] & free.ravel()[b.ravel()]
        step = cell * math.hypot(di, dj)
        w = 0.5 * (weight.ravel()[a.ravel()] + weight.ravel()[b.ravel()]) * step
        rows.append(a.ravel()[fa])
        cols.append(b.ravel()[fa])
        vals.append(w[fa])
    graph = coo_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                       shape=(nx * ny, nx * ny)).tocsr()

    def nearest_free(p):
        i = int(round((p[0] - lo[0]) / cell))
        j = int(round((p[1] - lo[1]) / cell))
        fi, fj = np.nonzero(free)
        k = np.argmin((fi - i) ** 2 + (fj - j) ** 2)
        return int(ids[fi[k], fj[k]])

    s_id, g_id = nearest_free(start), nearest_free(goal)
    d, pred = dijkstra(graph, directed=False, indices=s_id, return_predecessors=True)
    if not np.isfinite(d[g_id]):
        raise ValueError(f"{region.name}: no water route from {start.tolist()} to "
                         f"{goal.tolist()} with clearance {clearance:.0f} m")
    chain = [g_id]
    while chain[-1] != s_id:
        chain.append(int(pred[chain[-1]]))
    cells = np.array(chain[::-1])
    raster = np.column_stack([gx[cells // ny], gy[cells % ny]])
    if region.clearance(start[None])[0] >= clearance:
        raster = np.vstack([start, raster])
    if region.clearance(goal[None])[0] >= clearance:
        raster = np.vstack([raster, goal])
    # String pulling: from each kept point jump to the farthest raster point still in sight.
    out = [raster[0]]
    i = 0
    n = len(raster)
    while i < n - 1:
        j = n - 1
        lo_j, hi_j = i + 1, n - 1
        # largest j in sight (checked greedily from far to near with a coarse-to-fine search)
        best = i + 1
        step = max(1, (hi_j - lo_j) // 8)
        j = hi_j
        while j > best:
            if segment_clear(region, raster[i], raster[j], clearance * 0.999):
                best = j
                break
            j -= step
        if best < hi_j:
            for k in range(min(hi_j, best + step), best, -1):
                if segment_clear(region, raster[i], raster[k], clearance * 0.999):
                    best = k
                    break
        out.append(raster[best])
        i = best
    return np.array(out)
