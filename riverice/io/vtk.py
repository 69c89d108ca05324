"""VTK XML output for ParaView, written by hand (no extra dependency).

* parcels as PolyData (``.vtp``): one vertex per parcel with its point data;
* the water mesh as an UnstructuredGrid (``.vtu``) of triangles with node data;
* a ParaView collection (``.pvd``) listing the files with their simulated time.

Files are ASCII XML, written atomically. z is 0 (the model is depth-averaged).
"""

from __future__ import annotations

from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from riverice.io.atomic import atomic_write_text


def _data_array(name: str, values: np.ndarray, components: int = 1) -> str:
    values = np.asarray(values)
    if values.dtype == bool:
        values = values.astype(np.int8)
    if np.issubdtype(values.dtype, np.integer):
        vtype, text = "Int64", " ".join(str(int(v)) for v in values.ravel())
    else:
        vtype, text = "Float64", " ".join(repr(float(v)) for v in values.ravel())
    return (
        f'<DataArray type="{vtype}" Name={quoteattr(name)} '
        f'NumberOfComponents="{components}" format="ascii">{text}</DataArray>'
    )


def _points3(xy: np.ndarray) -> np.ndarray:
    xy = np.asarray(xy, float).reshape(-1, 2)
    return np.column_stack([xy, np.zeros(xy.shape[0])])


def write_vtp(path: str | Path, points: np.ndarray, point_data: dict[str, np.ndarray]) -> Path:
    """Write points (n, 2) with per-point arrays (n,) or (n, 2) as a VTK PolyData file."""
    pts = _points3(points)
    n = pts.shape[0]
    arrays = []
    for name, arr in point_data.items():
        a = np.asarray(arr)
        if a.ndim == 2 and a.shape[1] == 2:
            arrays.append(_data_array(name, _points3(a), 3))
        else:
            arrays.append(_data_array(name, a))
    text = "\n".join(
        [
            '<?xml version="1.0"?>',
            '<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian">',
            "<PolyData>",
            f'<Piece NumberOfPoints="{n}" NumberOfVerts="{n}" NumberOfLines="0" '
            'NumberOfStrips="0" NumberOfPolys="0">',
            "<PointData>",
            *arrays,
            "</PointData>",
            "<Points>",
            _data_array("Points", pts, 3),
            "</Points>",
            "<Verts>",
            _data_array("connectivity", np.arange(n, dtype=np.int64)),
            _data_array("offsets", np.arange(1, n + 1, dtype=np.int64)),
            "</Verts>",
            "</Piece>",
            "</PolyData>",
            "</VTKFile>",
            "",
        ]
    )
    return atomic_write_text(path, text)


def write_vtu(
    path: str | Path, nodes: np.ndarray, triangles: np.ndarray, point_data: dict[str, np.ndarray]
) -> Path:
    """Write a triangle mesh with node arrays as a VTK UnstructuredGrid file."""
    pts = _points3(nodes)
    tris = np.asarray(triangles, np.int64)
    arrays = [_data_array(name, np.asarray(a)) for name, a in point_data.items()]
    text = "\n".join(
        [
            '<?xml version="1.0"?>',
            '<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian">',
            "<UnstructuredGrid>",
            f'<Piece NumberOfPoints="{pts.shape[0]}" NumberOfCells="{tris.shape[0]}">',
            "<PointData>",
            *arrays,
            "</PointData>",
            "<Points>",
            _data_array("Points", pts, 3),
            "</Points>",
            "<Cells>",
            _data_array("connectivity", tris.ravel()),
            _data_array("offsets", 3 * np.arange(1, tris.shape[0] + 1, dtype=np.int64)),
            _data_array("types", np.full(tris.shape[0], 5, dtype=np.int64)),  # VTK_TRIANGLE
            "</Cells>",
            "</Piece>",
            "</UnstructuredGrid>",
            "</VTKFile>",
            "",
        ]
    )
    return atomic_write_text(path, text)


def write_pvd(path: str | Path, entries: list[tuple[float, str]]) -> Path:
    """Write a ParaView collection of (time in s, relative file name) entries."""
    lines = [
        '<?xml version="1.0"?>',
        '<VTKFile type="Collection" version="1.0" byte_order="LittleEndian">',
        "<Collection>",
    ]
    lines += [
        f'<DataSet timestep="{t!r}" group="" part="0" file={quoteattr(f)}/>' for t, f in entries
    ]
    lines += ["</Collection>", "</VTKFile>", ""]
    return atomic_write_text(path, "\n".join(lines))
