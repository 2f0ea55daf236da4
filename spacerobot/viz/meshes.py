"""Meshes for the browser page: the quality setting, decimation, one copy per mesh.

A URDF's visual meshes are often CAD exports of tens of thousands of triangles each (the
Kinova and Z1 arms of example-robot-data: 355 000 in all, 32 MB of Collada text). The page
needs far fewer:

* :class:`MeshQuality` says how many triangles a mesh keeps on the page: ``full`` (the mesh
  files embedded untouched), a face budget per mesh (``5000``) or a fraction of the faces
  (``0.1``). :func:`mesh_quality` reads it from a string, a number or ``None``.
* :func:`decimate` reduces a triangle mesh to a face count with fast-simplification's
  quadric edge collapse; :func:`crease_split` splits its vertices along sharp edges so that
  the browser's smooth normals keep a CAD part's edges hard.
* :func:`page_geometry` turns one Pinocchio visual into the meshcat geometry of the page and
  the key (mesh file and scale) under which identical visuals share one embedded copy.

fast-simplification and meshcat are imported only inside the functions that use them.
"""

from __future__ import annotations

import base64
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ModelError, ViewerError

#: Faces a mesh keeps on the page by default (a 1 to 2 m robot looks the same as with the
#: full meshes at a browser window's size; the Kinova + Z1 page is 2 MB instead of 79).
DEFAULT_FACES = 5000
#: The smallest face budget accepted (a box has 12 triangles).
MIN_FACES = 12
#: Faces meeting at a sharper angle than this keep a hard edge on the page [deg].
CREASE_ANGLE = 40.0
_VALID = (f"valid: full (the meshes untouched), a face budget per mesh (an integer >= "
          f"{MIN_FACES}, e.g. {DEFAULT_FACES}) or a fraction of each mesh's faces (a number "
          f"between 0 and 1, e.g. 0.1)")


@dataclass(frozen=True)
class MeshQuality:
    """How many triangles each mesh keeps on the page.

    Args:
        faces: Face budget per mesh (meshes with fewer faces are kept as they are), or
            ``None``.
        fraction: Fraction of each mesh's faces kept, in (0, 1), or ``None``.
            Both ``None``: ``full``, the mesh files embedded untouched.

    Raises:
        ViewerError: On a budget below :data:`MIN_FACES`, a fraction outside (0, 1), or both.
    """

    faces: int | None = DEFAULT_FACES
    fraction: float | None = None

    def __post_init__(self) -> None:
        if self.faces is not None and self.fraction is not None:
            raise ViewerError(f"mesh quality: give a face budget or a fraction, not both; "
                              f"{_VALID}")
        if self.faces is not None and (isinstance(self.faces, bool)
                                       or not isinstance(self.faces, (int, np.integer))
                                       or self.faces < MIN_FACES):
            raise ViewerError(f"mesh quality {self.faces!r} is not a face budget; {_VALID}")
        if self.fraction is not None and not (0.0 < float(self.fraction) < 1.0):
            raise ViewerError(f"mesh quality {self.fraction!r} is not a fraction; {_VALID}")

    @property
    def full(self) -> bool:
        """Whether meshes are embedded untouched (their files as they are)."""
        return self.faces is None and self.fraction is None

    def target(self, n_faces: int) -> int:
        """Faces a mesh of ``n_faces`` faces keeps (at least 4, at most ``n_faces``)."""
        if self.faces is not None:
            return min(n_faces, int(self.faces))
        if self.fraction is not None:
            return min(n_faces, max(4, int(round(self.fraction * n_faces))))
        return n_faces

    def __str__(self) -> str:
        if self.faces is not None:
            return f"{self.faces} faces per mesh"
        if self.fraction is not None:
            return f"{self.fraction:g} of the faces"
        return "full"


def mesh_quality(value: MeshQuality | str | int | float | None) -> MeshQuality:
    """The :class:`MeshQuality` of ``value``.

    Args:
        value: ``"full"``, a face budget (``5000``, ``"5000"``), a fraction (``0.1``,
            ``"0.1"``), a :class:`MeshQuality`, or ``None`` for the default
            (:data:`DEFAULT_FACES` faces per mesh).

    Raises:
        ViewerError: On anything else; the message lists the valid forms.
    """
    if value is None:
        return MeshQuality()
    if isinstance(value, MeshQuality):
        return value
    if isinstance(value, bool):
        raise ViewerError(f"mesh quality {value!r} not understood; {_VALID}")
    if isinstance(value, (int, np.integer)):
        return MeshQuality(faces=int(value))
    if isinstance(value, (float, np.floating)):
        if float(value).is_integer() and value >= 1:  # 5000.0: a budget written as a float
            return MeshQuality(faces=int(value))
        return MeshQuality(faces=None, fraction=float(value))
    if isinstance(value, str):
        text = value.strip().lower()
        if text == "full":
            return MeshQuality(faces=None)
        try:
            return MeshQuality(faces=int(text))
        except ValueError:
            pass
        try:
            number = float(text)
        except ValueError:
            raise ViewerError(f"mesh quality '{value}' not understood; {_VALID}") from None
        if not math.isfinite(number):
            raise ViewerError(f"mesh quality '{value}' not understood; {_VALID}")
        return MeshQuality(faces=None, fraction=number)
    raise ViewerError(f"mesh quality {value!r} not understood; {_VALID}")


# -- triangle meshes -------------------------------------------------------------------------
def merge_vertices(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """One vertex per distinct position a face uses, faces renumbered, degenerate faces dropped.

    An STL file (a triangle soup) or a Collada file split at its normals' seams becomes a
    connected mesh that decimation can collapse across; vertices no face uses (the UR5
    wrist's Collada file has 26) are left out.
    """
    corners = np.asarray(vertices, dtype=float)[np.asarray(faces, dtype=np.int64).reshape(-1)]
    merged = _unique_rows(corners)
    if merged is None:
        unique, inverse = np.unique(corners, axis=0, return_inverse=True)
    else:
        unique, inverse = merged
    tri = inverse.reshape(-1, 3)
    keep = (tri[:, 0] != tri[:, 1]) & (tri[:, 1] != tri[:, 2]) & (tri[:, 0] != tri[:, 2])
    return unique, tri[keep]


def _unique_rows(rows: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """``np.unique(rows, axis=0, return_inverse=True)`` bit for bit, ~3x faster.

    A lexsort of the columns instead of a sort of the rows as structured values (~0.2 s a
    CAD mesh). ``None`` (the caller falls back to ``np.unique``) for no rows, a non-finite
    value or a position written both as 0.0 and -0.0 (which of them ``np.unique`` keeps
    depends on its unstable sort).
    """
    if rows.ndim != 2 or len(rows) == 0 or not np.isfinite(rows).all():
        return None
    order = np.lexsort(rows.T[::-1])  # by column 0, then 1, then 2 (stable)
    ranked = rows[order]
    new = np.empty(len(ranked), dtype=bool)  # the first row of each distinct position
    new[0] = True
    np.any(ranked[1:] != ranked[:-1], axis=1, out=new[1:])
    group = np.cumsum(new) - 1
    first = np.flatnonzero(new)
    bits = ranked.view(np.uint64)
    if not (bits == bits[first][group]).all():  # 0.0 and -0.0 in one position
        return None
    inverse = np.empty(len(ranked), dtype=np.intp)
    inverse[order] = group
    return ranked[first], inverse


def decimate(vertices: np.ndarray, faces: np.ndarray, target: int
             ) -> tuple[np.ndarray, np.ndarray]:
    """The mesh reduced to at most ``target`` faces.

    Quadric edge collapse (fast-simplification) first; where it stalls above ``target``
    (it refuses collapses that fold a face over, which thin parts and open borders run into
    at low budgets), vertex clustering on a grid as coarse as needed finishes the job.

    Args:
        vertices: ``(n, 3)`` vertex positions [m].
        faces: ``(m, 3)`` vertex indices of the triangles.
        target: Faces to keep (>= 4); a mesh with no more faces is returned merged, not
            reduced.

    Returns:
        ``(vertices, faces)`` of the reduced mesh, with at most ``target`` faces.
    """
    verts, tri = merge_vertices(vertices, faces)
    if len(tri) <= target:
        return verts, tri
    import fast_simplification

    # agg = 3 (fast-simplification's default: 7) keeps the outline: a mesh's bounds move by
    # < 1 % of its size at 1000 faces instead of up to 10 %
    out_v, out_f = fast_simplification.simplify(verts, tri.astype(np.int32),
                                                target_count=target, agg=3.0)
    verts, tri = np.asarray(out_v, dtype=float), np.asarray(out_f, dtype=np.int64)
    if len(tri) > target:
        verts, tri = _cluster_to(verts, tri, target)
    return verts, tri


def _cluster(vertices: np.ndarray, faces: np.ndarray, cell: float
             ) -> tuple[np.ndarray, np.ndarray]:
    """Vertex clustering: one vertex (the mean) per grid cell of size ``cell`` [m]."""
    keys = np.floor((vertices - vertices.min(axis=0)) / cell).astype(np.int64)
    _, inverse = np.unique(keys, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    count = np.bincount(inverse)
    mean = np.stack([np.bincount(inverse, weights=vertices[:, k]) for k in range(3)],
                    axis=1) / count[:, None]
    tri = inverse[faces]
    keep = (tri[:, 0] != tri[:, 1]) & (tri[:, 1] != tri[:, 2]) & (tri[:, 0] != tri[:, 2])
    tri = tri[keep]
    _, first = np.unique(np.sort(tri, axis=1), axis=0, return_index=True)
    return mean, tri[np.sort(first)]


def _cluster_to(vertices: np.ndarray, faces: np.ndarray, target: int
                ) -> tuple[np.ndarray, np.ndarray]:
    """The finest vertex clustering with at most ``target`` faces (bisection on the cell)."""
    lo, hi = 0.0, float(np.max(np.ptp(vertices, axis=0)))  # one cell: no face left
    best = _cluster(vertices, faces, hi)
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        out = _cluster(vertices, faces, mid)
        if len(out[1]) <= target:
            hi, best = mid, out
        else:
            lo = mid
    return best


def face_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Unit normals of the triangles (zero for a degenerate one)."""
    v = vertices[faces]
    n = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])
    length = np.linalg.norm(n, axis=1, keepdims=True)
    return np.divide(n, length, out=np.zeros_like(n), where=length > 0)


def crease_split(vertices: np.ndarray, faces: np.ndarray, angle: float = CREASE_ANGLE
                 ) -> tuple[np.ndarray, np.ndarray]:
    """The mesh with its vertices split along the edges sharper than ``angle`` [deg].

    The browser computes smooth vertex normals from shared vertices; a vertex shared by
    faces across a sharp edge would round that edge off. Here the corners of a vertex stay
    one vertex only where they are joined through edges whose two faces meet at less than
    ``angle``; the faces (count and positions) are unchanged.
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    faces = np.asarray(faces, dtype=np.int64)
    m = len(faces)
    if m == 0:
        return vertices, faces
    normals = face_normals(vertices, faces)
    corner = np.arange(3 * m).reshape(m, 3)
    # half-edges: (start vertex, end vertex) with their corners, face by face
    start, end = faces.reshape(-1), faces[:, [1, 2, 0]].reshape(-1)
    c_start, c_end = corner.reshape(-1), corner[:, [1, 2, 0]].reshape(-1)
    face = np.repeat(np.arange(m), 3)
    lo, hi = np.minimum(start, end), np.maximum(start, end)
    order = np.lexsort((hi, lo))
    same = (lo[order][1:] == lo[order][:-1]) & (hi[order][1:] == hi[order][:-1])
    a, b = order[:-1][same], order[1:][same]  # two half-edges of one edge
    smooth = np.einsum("ij,ij->i", normals[face[a]], normals[face[b]]) \
        >= math.cos(math.radians(angle))
    a, b = a[smooth], b[smooth]
    flipped = start[a] == end[b]  # consistent winding: the other face runs the edge backwards
    left = np.concatenate([c_start[a], c_end[a]])
    right = np.concatenate([np.where(flipped, c_end[b], c_start[b]),
                            np.where(flipped, c_start[b], c_end[b])])
    graph = coo_matrix((np.ones(len(left)), (left, right)), shape=(3 * m, 3 * m))
    _, label = connected_components(graph, directed=False)
    first = np.zeros(label.max() + 1, dtype=np.int64)
    first[label[::-1]] = np.arange(3 * m)[::-1]  # a corner of each group
    return vertices[faces.reshape(-1)[first]], label.reshape(m, 3)


def _dae_inline_images(text: str, folder: Path, where: str) -> str:
    """Replace image file references of a Collada file by data URIs (no file requests)."""
    def embed(match: re.Match[str]) -> str:
        ref = match.group(1).strip()
        if ref.startswith("data:"):
            return match.group(0)
        path = Path(ref[7:] if ref.startswith("file://") else ref)
        path = path if path.is_absolute() else folder / path
        if not path.is_file():
            raise ModelError(f"{where}: texture '{ref}' not found (looked for {path})")
        kind = "jpeg" if path.suffix.lower() in (".jpg", ".jpeg") else "png"
        data = base64.b64encode(path.read_bytes()).decode()
        return f"<init_from>data:image/{kind};base64,{data}</init_from>"

    def images(block: re.Match[str]) -> str:
        return re.sub(r"<init_from>(.*?)</init_from>", embed, block.group(0), flags=re.S)

    return re.sub(r"<library_images>.*?</library_images>", images, text, flags=re.S)


# -- the page's geometries -------------------------------------------------------------------
class _IndexedMesh:
    """A meshcat BufferGeometry of positions and triangle indices (16-bit when they fit).

    meshcat's ``TriangularMeshGeometry`` always sends 32-bit indices; half of a decimated
    mesh's bytes are its indices, and meshcat's msgpack decoder knows ``Uint16Array``.
    """

    def __init__(self, vertices: np.ndarray, faces: np.ndarray) -> None:
        import uuid

        self.uuid = str(uuid.uuid1())
        self.vertices = np.asarray(vertices, dtype=np.float32)
        self.faces = np.asarray(faces, dtype=np.uint16 if len(vertices) <= 65536
                                else np.uint32)

    def intrinsic_transform(self) -> np.ndarray:
        """Identity: the vertices are placed by the object's transform (meshcat's API)."""
        return np.eye(4)

    def lower_in_object(self, object_data: dict[str, Any]) -> dict[str, Any]:
        """Add the geometry to a meshcat object's JSON (meshcat's API)."""
        object_data["geometries"].append(self.lower(object_data))
        return self.uuid  # type: ignore[return-value]

    def lower(self, object_data: dict[str, Any] | None = None) -> dict[str, Any]:
        """The three.js JSON of the geometry (typed arrays as msgpack extensions)."""
        import umsgpack

        codes = {np.dtype(np.float32): ("Float32Array", 0x17),
                 np.dtype(np.uint16): ("Uint16Array", 0x14),  # msgpack-lite's code
                 np.dtype(np.uint32): ("Uint32Array", 0x16)}

        def pack(x: np.ndarray, size: int) -> dict[str, Any]:
            name, code = codes[x.dtype]
            return {"itemSize": size, "type": name, "normalized": False,
                    "array": umsgpack.Ext(code, np.ascontiguousarray(x).tobytes())}

        return {"uuid": self.uuid, "type": "BufferGeometry",
                "data": {"attributes": {"position": pack(self.vertices, 3)},
                         "index": pack(self.faces, 1)}}


@dataclass
class PageGeometry:
    """One visual's geometry on the page.

    Attributes:
        geometry: The meshcat geometry.
        local: Its fixed transform in the visual's frame (4x4; mesh scale included for
            files embedded untouched).
        key: Visuals with the same key (mesh file and scale) share one embedded copy;
            ``None`` for primitives.
        faces: Triangles on the page (``None`` for primitives and files embedded as they
            are).
        source_faces: Triangles of the mesh as loaded (``None`` for primitives).
    """

    geometry: Any
    local: np.ndarray
    key: tuple[str, tuple[float, ...]] | None = None
    faces: int | None = None
    source_faces: int | None = None


def bvh_mesh(geom: Any) -> tuple[np.ndarray, np.ndarray]:
    """Vertices [m] (mesh scale applied, as Pinocchio loaded them) and faces of a mesh."""
    from operator import itemgetter

    vertices = np.asarray(geom.vertices(), dtype=float).reshape(-1, 3)
    corners = itemgetter(0, 1, 2)  # (the fastest way through coal's Triangle objects)
    faces = np.array(list(map(corners, map(geom.tri_indices, range(geom.num_tris)))),
                     dtype=np.int64).reshape(-1, 3)
    return vertices, faces


def mesh_key(obj: Any) -> tuple[str, tuple[float, ...]]:
    """The mesh file (resolved) and scale of a mesh visual: visuals sharing it share a copy."""
    return (str(Path(obj.meshPath).resolve()),
            tuple(float(s) for s in np.asarray(obj.meshScale, dtype=float)))


def page_mesh(obj: Any, quality: MeshQuality,
              cache: dict[tuple[str, tuple[float, ...]], PageGeometry] | None = None
              ) -> PageGeometry:
    """The page geometry of a mesh visual at ``quality`` (``obj``: a ``pin.GeometryObject``).

    ``full`` embeds the mesh file as it is (meshcat parses it in the browser, scaled by the
    transform); otherwise the mesh as Pinocchio loaded it (scale applied) is decimated to
    the quality's face count and split at its sharp edges. ``cache`` holds the geometries
    made so far by :func:`mesh_key`: a visual of the same mesh gets the same object.
    """
    import meshcat.geometry as mg

    key = mesh_key(obj)
    if cache is not None and key in cache:
        return cache[key]
    path = Path(obj.meshPath)
    scale = np.asarray(obj.meshScale, dtype=float)
    if quality.full:
        suffix = path.suffix.lower()
        if suffix == ".dae":
            text = _dae_inline_images(path.read_text(errors="replace"), path.parent,
                                      f"visual '{obj.name}'")
            # (meshcat 0.3.2's DaeMeshGeometry() is broken)
            shape: Any = mg.MeshGeometry(text, "dae")
        elif suffix == ".stl":
            shape = mg.StlMeshGeometry.from_file(str(path))
        else:
            shape = mg.ObjMeshGeometry.from_file(str(path))
        local = np.eye(4)
        local[:3, :3] = np.diag(scale)
        page = PageGeometry(shape, local, key, None, int(obj.geometry.num_tris))
    else:
        vertices, faces = bvh_mesh(obj.geometry)
        verts, tri = decimate(vertices, faces, quality.target(len(faces)))
        if np.prod(scale) < 0:  # a mirroring scale turned the faces inside out
            tri = tri[:, ::-1]
        verts, tri = crease_split(verts, tri)
        page = PageGeometry(_IndexedMesh(verts, tri), np.eye(4), key, len(tri), len(faces))
    if cache is not None:
        cache[key] = page
    return page


def placeholder_geometry() -> _IndexedMesh:
    """A one-triangle geometry standing for a mesh embedded elsewhere on the page."""
    return _IndexedMesh(np.zeros((3, 3)), np.array([[0, 1, 2]]))


def tagged_mesh(geometry: Any, material: Any, user_data: dict[str, Any]) -> Any:
    """A meshcat ``Mesh`` whose three.js object carries ``user_data`` (its ``userData``)."""
    import meshcat.geometry as mg

    class _Tagged(mg.Mesh):  # type: ignore[misc]
        def lower(self) -> dict[str, Any]:
            data: dict[str, Any] = super().lower()
            data["object"]["userData"] = dict(user_data)
            return data

    return _Tagged(geometry, material)
