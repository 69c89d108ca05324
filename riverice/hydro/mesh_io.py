"""Read and write :class:`~riverice.hydro.mesh.TriangleMesh` files through meshio (optional).

meshio (``pip install meshio``, the ``mesh`` extra) handles the formats (VTU, Gmsh
MSH, XDMF, ...). The mesh is stored as points (x, y, z = bed elevation, m), the
``triangle`` cells and the boundary edges as ``line`` cells; an integer cell field
``boundary_tag`` (0 inflow, 1 outflow, 2 wall; -1 on triangles) keeps the tags and a
point field ``bed`` the bed elevation. On reading a file from elsewhere without
``boundary_tag``, Gmsh physical groups named ``inflow``/``outflow``/``wall`` on line cells
are used, and any other boundary edge is a wall.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from riverice.hydro.mesh import BOUNDARY_TAGS, TriangleMesh

_CODES = {name: k for k, name in enumerate(BOUNDARY_TAGS)}


def _meshio():
    try:
        import meshio
    except ImportError:  # pragma: no cover - exercised only without meshio
        raise ImportError(
            "reading and writing mesh files needs meshio: pip install 'riverice[mesh]' "
            "(or pip install meshio)"
        ) from None
    return meshio


def write_mesh(mesh: TriangleMesh, path: str | Path, file_format: str | None = None) -> Path:
    """Write ``mesh`` to ``path`` (format from the suffix, or ``file_format``) and return the path.

    Parameters
    ----------
    mesh : TriangleMesh
        The mesh with bed and boundary tags.
    path : str or Path
        Output file, e.g. ``reach.vtu``.
    file_format : str, optional
        A meshio format name, overriding the suffix.
    """
    meshio = _meshio()
    path = Path(path)
    points = np.column_stack([mesh.nodes, mesh.bed])
    codes = np.array([_CODES[t] for t in mesh.edge_tags], dtype=np.int64)
    out = meshio.Mesh(
        points,
        [("triangle", mesh.triangles), ("line", mesh.boundary_edges)],
        point_data={"bed": mesh.bed},
        cell_data={"boundary_tag": [np.full(mesh.n_triangles, -1, np.int64), codes]},
    )
    meshio.write(path, out, file_format=file_format)
    return path


def read_mesh(path: str | Path, file_format: str | None = None) -> TriangleMesh:
    """Read a triangle mesh written by :func:`write_mesh` (or any meshio file with triangles).

    Parameters
    ----------
    path : str or Path
        Input file.
    file_format : str, optional
        A meshio format name, overriding the suffix.

    Raises
    ------
    ValueError
        If the file has no triangle cells (the message lists the cell types found), or
        the mesh is invalid (see :class:`TriangleMesh`).
    """
    meshio = _meshio()
    m = meshio.read(Path(path), file_format=file_format)
    types = [block.type for block in m.cells]
    if "triangle" not in types:
        raise ValueError(f"{path}: no triangle cells (found {', '.join(types) or 'none'})")
    tri = np.concatenate([b.data for b in m.cells if b.type == "triangle"])
    nodes = np.asarray(m.points[:, :2], np.float64)
    if "bed" in m.point_data:
        bed = np.asarray(m.point_data["bed"], np.float64).ravel()
    elif m.points.shape[1] > 2:
        bed = np.asarray(m.points[:, 2], np.float64)
    else:
        bed = 0.0
    # orient every triangle counter-clockwise (other writers may not)
    p = nodes[tri]
    cross = (p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1]) - (p[:, 1, 1] - p[:, 0, 1]) * (
        p[:, 2, 0] - p[:, 0, 0]
    )
    tri = np.where((cross < 0)[:, None], tri[:, [0, 2, 1]], tri)
    tags: dict[str, list[np.ndarray]] = {t: [] for t in BOUNDARY_TAGS}
    names = {int(v[0]): k for k, v in m.field_data.items()} if m.field_data else {}
    for k, block in enumerate(m.cells):
        if block.type != "line":
            continue
        if "boundary_tag" in m.cell_data:
            code = np.asarray(m.cell_data["boundary_tag"][k]).ravel()
            for name, c in _CODES.items():
                tags[name].append(block.data[code == c])
        elif "gmsh:physical" in m.cell_data:
            phys = np.asarray(m.cell_data["gmsh:physical"][k]).ravel()
            for value in np.unique(phys):
                name = names.get(int(value))
                if name in _CODES:
                    tags[name].append(block.data[phys == value])
    boundary = {t: np.concatenate(v) for t, v in tags.items() if v}
    return TriangleMesh(nodes, tri, bed, boundary)
