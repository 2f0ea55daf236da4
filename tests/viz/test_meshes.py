"""Meshes for the browser page: the quality setting, decimation to a face budget (bounds
kept), the split along sharp edges, the 16-bit indices."""

from __future__ import annotations

import numpy as np
import pytest

from spacerobot.errors import ViewerError
from spacerobot.model.description import erd_share_dir
from spacerobot.viz.meshes import (
    DEFAULT_FACES,
    MeshQuality,
    _IndexedMesh,
    bvh_mesh,
    crease_split,
    decimate,
    merge_vertices,
    mesh_quality,
)

Z1_MESHES = "example-robot-data/robots/z1_description/meshes/visual"


def _sphere(n_lat: int = 80, n_lon: int = 160, radii=(0.3, 0.2, 0.1)) -> tuple:
    """A UV ellipsoid: 2·n_lon·(n_lat - 1) triangles, a closed mesh."""
    theta = np.linspace(0, np.pi, n_lat + 1)[1:-1]
    phi = np.linspace(0, 2 * np.pi, n_lon, endpoint=False)
    th, ph = np.meshgrid(theta, phi, indexing="ij")
    ring = np.stack([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)], -1)
    verts = np.vstack([[0, 0, 1], ring.reshape(-1, 3), [0, 0, -1]]) * radii
    idx = 1 + np.arange((n_lat - 1) * n_lon).reshape(n_lat - 1, n_lon)
    nxt = np.roll(idx, -1, axis=1)
    faces = [np.stack([np.zeros(n_lon, int), idx[0], nxt[0]], 1)]
    for i in range(n_lat - 2):
        faces += [np.stack([idx[i], idx[i + 1], nxt[i + 1]], 1),
                  np.stack([idx[i], nxt[i + 1], nxt[i]], 1)]
    last = len(verts) - 1
    faces.append(np.stack([np.full(n_lon, last), nxt[-1], idx[-1]], 1))
    return verts, np.vstack(faces)


def _cube() -> tuple[np.ndarray, np.ndarray]:
    verts = np.array([[x, y, z] for x in (0.0, 1) for y in (0.0, 1) for z in (0.0, 1)])
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    faces = np.array([t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))])
    return verts, faces


def _bounds_shift(before: np.ndarray, after: np.ndarray) -> float:
    """Largest move of a bounding-box face, as a fraction of the mesh's size."""
    moved = np.r_[after.min(0) - before.min(0), after.max(0) - before.max(0)]
    return float(np.abs(moved).max() / np.ptp(before, axis=0).max())


@pytest.mark.parametrize("budget", [5000, 1000, 200])
def test_decimation_meets_the_budget_and_keeps_the_bounds(budget):
    verts, faces = _sphere()
    assert len(faces) == 2 * 160 * 79
    out_v, out_f = decimate(verts, faces, budget)
    assert 0.9 * budget <= len(out_f) <= budget
    assert _bounds_shift(verts, out_v) < 0.03
    assert out_f.min() >= 0 and out_f.max() < len(out_v)
    # the surface is still the ellipsoid: every kept vertex lies on it (within 3 % of r)
    r = np.linalg.norm(out_v / [0.3, 0.2, 0.1], axis=1)
    assert np.all(np.abs(r - 1.0) < 0.03)


def test_decimation_of_a_cad_mesh_where_edge_collapse_stalls():
    """The Z1 gripper (43 404 faces, an open border) stalls near 3 600 faces under quadric
    edge collapse: vertex clustering takes it to the budget."""
    import coal

    path = erd_share_dir() / Z1_MESHES / "z1_GripperStator.dae"
    verts, faces = bvh_mesh(coal.MeshLoader().load(str(path), np.ones(3)))
    assert len(faces) == 43404
    for budget in (DEFAULT_FACES, 500):
        out_v, out_f = decimate(verts, faces, budget)
        assert 0.8 * budget <= len(out_f) <= budget, budget
        assert _bounds_shift(verts, out_v) < 0.03, budget


def test_a_mesh_under_its_budget_is_only_merged():
    verts, faces = _cube()
    soup = verts[faces].reshape(-1, 3)  # an STL's triangle soup: 36 vertices
    orphan = np.vstack([soup, [[5.0, 5.0, 5.0]]])  # and one no face uses
    out_v, out_f = decimate(orphan, np.arange(36).reshape(12, 3), 100)
    assert len(out_v) == 8 and len(out_f) == 12
    np.testing.assert_array_equal(out_v[out_f], soup.reshape(12, 3, 3))


def test_crease_split_keeps_the_faces_and_hardens_sharp_edges():
    verts, faces = _cube()
    out_v, out_f = crease_split(verts, faces)
    np.testing.assert_array_equal(out_v[out_f], verts[faces])  # the same triangles
    assert len(out_v) == 24  # each side of the cube its own 4 corners (90° > 40°)
    smooth_v, smooth_f = merge_vertices(*_sphere(20, 40))
    split_v, split_f = crease_split(smooth_v, smooth_f)
    assert len(split_v) == len(smooth_v)  # nothing sharp on an ellipsoid at this resolution
    np.testing.assert_array_equal(split_v[split_f], smooth_v[smooth_f])


def test_indices_are_16_bit_when_they_fit():
    verts, faces = _sphere(20, 40)
    lowered = _IndexedMesh(verts, faces).lower()
    index = lowered["data"]["index"]
    assert index["type"] == "Uint16Array" and index["array"].type == 0x14
    assert len(index["array"].data) == 2 * faces.size
    np.testing.assert_array_equal(np.frombuffer(index["array"].data, np.uint16), faces.ravel())
    big = _IndexedMesh(np.zeros((70000, 3)), np.array([[0, 1, 69999]]))
    assert big.lower()["data"]["index"]["type"] == "Uint32Array"


@pytest.mark.parametrize(("value", "expected"), [
    (None, MeshQuality(faces=DEFAULT_FACES)), ("full", MeshQuality(faces=None)),
    (" FULL ", MeshQuality(faces=None)), ("2000", MeshQuality(faces=2000)),
    (2000, MeshQuality(faces=2000)), (2000.0, MeshQuality(faces=2000)),
    ("0.25", MeshQuality(faces=None, fraction=0.25)),
    (0.25, MeshQuality(faces=None, fraction=0.25))])
def test_mesh_quality_forms(value, expected):
    assert mesh_quality(value) == expected


def test_mesh_quality_targets():
    assert MeshQuality(faces=1000).target(50000) == 1000
    assert MeshQuality(faces=1000).target(300) == 300
    assert MeshQuality(faces=None, fraction=0.1).target(50000) == 5000
    assert MeshQuality(faces=None).full and MeshQuality(faces=None).target(7) == 7


@pytest.mark.parametrize("value", ["", "abc", "0", "11", "-5", "1.0", "1.5", "-0.1", "nan",
                                   "inf", "10%", True, 0.0, 1.0, -3, [100]])
def test_bad_mesh_quality_lists_the_valid_forms(value):
    with pytest.raises(ViewerError) as info:
        mesh_quality(value)
    message = str(info.value)
    assert "\n" not in message and "mesh quality" in message
    assert "full" in message and "face budget" in message and "fraction" in message


@pytest.mark.parametrize("scale", [(1.0, 1.0, 1.0), (-1.0, 1.0, 1.0), (2.0, -0.5, -1.0)])
def test_page_mesh_faces_point_outwards_under_any_scale(scale):
    """The scale is in the page's vertices (Pinocchio applies it on loading); a mirroring
    one would turn the faces inside out, which the browser would not draw."""
    from types import SimpleNamespace

    import coal

    from spacerobot.viz.meshes import page_mesh

    path = (erd_share_dir() / "example-robot-data/robots/double_pendulum_description"
            / "meshes/link2.stl")
    obj = SimpleNamespace(name="link2", meshPath=str(path), meshScale=np.array(scale),
                          geometry=coal.MeshLoader().load(str(path), np.array(scale)))
    page = page_mesh(obj, MeshQuality(faces=200))
    verts = page.geometry.vertices.astype(float)
    tri = page.geometry.faces.astype(np.int64)
    assert page.faces == len(tri) <= 200 and page.source_faces == 424
    # a closed mesh whose faces point out has a positive signed volume: here |det(scale)|
    # times the full mesh's at scale 1
    def volume(verts: np.ndarray, tri: np.ndarray) -> float:
        v = verts[tri]
        return float(np.einsum("ij,ij->i", v[:, 0], np.cross(v[:, 1], v[:, 2])).sum() / 6.0)

    unit = volume(*bvh_mesh(coal.MeshLoader().load(str(path), np.ones(3))))
    assert unit > 0
    assert volume(verts, tri) == pytest.approx(abs(np.prod(scale)) * unit, rel=0.05)
    np.testing.assert_array_equal(page.local, np.eye(4))
    cache: dict = {}
    assert page_mesh(obj, MeshQuality(faces=200), cache) is page_mesh(obj, MeshQuality(), cache)
