"""The 24 toys of the experiment as data (paper §4.1, Fig. 6B; docs/world.md).

Four categories x six instances; groups data1, data2 (learning) and test (generalization), two
instances per category in each. Instances of a category differ in colour, size and detail;
categories differ in SHAPE: a stuffed toy is the pybullet_data teddy mesh sitting upright, a ball
is a sphere, a maraca is an ellipsoidal head on a thin handle lying on its side, a spray can is a
standing cylinder with a cap and a nozzle. Colours are drawn from one shared palette, so colour
alone does not tell the categories apart.

Every toy is described in its own frame: origin at the centre of its footprint on the table, z up.
Geometry is given as primitive :class:`Part` records; :mod:`cogarch.world.scene` turns them into
pybullet visual shapes. Nothing here imports pybullet.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache
from typing import Literal

import numpy as np

from cogarch.errors import InputError
from cogarch.names import CATEGORIES, GROUPS

__all__ = ["CATALOGUE", "PALETTE", "Part", "Toy", "group_toys", "outline", "toy"]

RGBA = tuple[float, float, float, float]
Vec3 = tuple[float, float, float]

#: Shared colour palette (RGBA); every category draws from it.
PALETTE: dict[str, RGBA] = {
    "red": (0.85, 0.12, 0.10, 1.0),
    "orange": (0.95, 0.50, 0.08, 1.0),
    "yellow": (0.95, 0.85, 0.15, 1.0),
    "green": (0.15, 0.65, 0.20, 1.0),
    "blue": (0.15, 0.30, 0.85, 1.0),
    "purple": (0.50, 0.20, 0.65, 1.0),
    "pink": (0.95, 0.55, 0.70, 1.0),
    "brown": (0.50, 0.30, 0.15, 1.0),
    "white": (0.95, 0.95, 0.93, 1.0),
    "black": (0.10, 0.10, 0.10, 1.0),
    "grey": (0.60, 0.60, 0.62, 1.0),
}

SPHERE_MESH = "sphere_smooth.obj"  # unit sphere (radius 1) from pybullet_data
SOCCER_MESH = "soccerball.obj"  # textured ball of diameter 1 from pybullet_data
TEDDY_MESH = "teddy2_VHACD_CHs.obj"  # teddy, Y up, from pybullet_data
BEACH_TEXTURE = "checker_blue.png"  # pybullet_data texture, wraps a sphere like a beach ball

# Teddy mesh bounds in mesh units (x, y = up, z), read from the OBJ once.
_TEDDY_MIN: Vec3 = (0.298, 0.195, 0.009)
_TEDDY_MAX: Vec3 = (1.059, 1.127, 0.637)


@dataclass(frozen=True)
class Part:
    """One primitive visual shape of a toy, posed in the toy's frame.

    ``kind`` is ``"mesh"`` (``mesh`` file from pybullet_data scaled by ``scale``), ``"cylinder"``
    (``radius``, ``length`` along its local z) or ``"box"`` (``half_extents``). ``euler`` is the
    roll/pitch/yaw of the part in the toy frame. ``texture`` optionally names a pybullet_data
    image, multiplied by ``rgba``.
    """

    kind: Literal["mesh", "cylinder", "box"]
    rgba: RGBA
    position: Vec3 = (0.0, 0.0, 0.0)
    euler: Vec3 = (0.0, 0.0, 0.0)
    mesh: str = ""
    scale: Vec3 = (1.0, 1.0, 1.0)
    radius: float = 0.0
    length: float = 0.0
    half_extents: Vec3 = (0.0, 0.0, 0.0)
    texture: str | None = None


@dataclass(frozen=True)
class Toy:
    """A catalogue entry: identity, ground-truth category, group and geometry.

    ``footprint`` is the half-length and half-width of the toy's footprint along its own x and y
    axes, ``height`` the top of the toy above the table (metres); ``colour`` / ``accent`` name
    :data:`PALETTE` entries; ``size`` is the toy's characteristic size in metres and ``detail``
    names its distinguishing detail.
    """

    id: str
    category: str
    group: str
    colour: str
    accent: str
    size: float
    detail: str
    parts: tuple[Part, ...]
    footprint: tuple[float, float]
    height: float

    @property
    def radius(self) -> float:
        """Radius of the circle around the footprint (metres)."""
        return math.hypot(*self.footprint)


def _sphere(radius: float, rgba: RGBA, position: Vec3, texture: str | None = None) -> Part:
    return Part("mesh", rgba, position, mesh=SPHERE_MESH, scale=(radius,) * 3, texture=texture)


def _stuffed_toy(
    n: int, group: str, colour: str, accent: str, scale: float, detail: str, girth: float = 1.0
) -> Toy:
    """Teddy mesh sitting upright; ``girth`` widens it; detail: plain / scarf / bow / ears."""
    sx, sy, sz = scale * girth, scale, scale * girth
    lo, hi = _TEDDY_MIN, _TEDDY_MAX
    centre = ((lo[0] + hi[0]) / 2, (lo[2] + hi[2]) / 2)
    # Rotating +90 deg about x maps mesh (x, y, z) to (x, -z, y): y becomes up.
    offset = (-sx * centre[0], sz * centre[1], -sy * lo[1])
    height = sy * (hi[1] - lo[1])
    half_x, half_y = sx * (hi[0] - lo[0]) / 2, sz * (hi[2] - lo[2]) / 2
    parts = [
        Part(
            "mesh",
            PALETTE[colour],
            offset,
            (math.pi / 2, 0.0, 0.0),
            mesh=TEDDY_MESH,
            scale=(sx, sy, sz),
        )
    ]
    if detail == "scarf":
        parts.append(
            Part(
                "cylinder",
                PALETTE[accent],
                (0.0, 0.0, 0.56 * height),
                radius=0.27 * half_x * 2,
                length=0.06 * height,
            )
        )
    elif detail == "bow":
        for side in (-1.0, 1.0):
            parts.append(
                _sphere(0.06 * height, PALETTE[accent], (side * 0.05 * height, 0.0, 0.98 * height))
            )
    elif detail == "ears":
        for side in (-1.0, 1.0):
            parts.append(
                _sphere(0.07 * height, PALETTE[accent], (side * 0.22 * height, 0.0, 0.93 * height))
            )
    return Toy(
        f"stuffed_toy_{n}",
        "stuffed_toy",
        group,
        colour,
        accent,
        height,
        detail,
        tuple(parts),
        (half_x, half_y),
        height + (0.06 * height if detail == "bow" else 0.0),
    )


def _ball(n: int, group: str, colour: str, accent: str, radius: float, detail: str) -> Toy:
    """Sphere resting on the table; detail: plain / soccer / band / beach / dots."""
    centre = (0.0, 0.0, radius)
    rgba = PALETTE[colour]
    if detail == "soccer":
        parts = [Part("mesh", rgba, centre, mesh=SOCCER_MESH, scale=(2 * radius,) * 3)]
    elif detail == "beach":
        parts = [_sphere(radius, rgba, centre, texture=BEACH_TEXTURE)]
    else:
        parts = [_sphere(radius, rgba, centre)]
    if detail == "band":
        parts.append(
            Part("cylinder", PALETTE[accent], centre, radius=1.02 * radius, length=0.35 * radius)
        )
    elif detail == "dots":
        for k in range(6):  # on the upper half, 40 degrees above the equator
            a = 2 * math.pi * k / 6
            ring, up = 0.95 * radius * math.cos(0.7), 0.95 * radius * math.sin(0.7)
            dot = (ring * math.cos(a), ring * math.sin(a), radius + up)
            parts.append(_sphere(0.25 * radius, PALETTE[accent], dot))
    return Toy(
        f"ball_{n}",
        "ball",
        group,
        colour,
        accent,
        2 * radius,
        detail,
        tuple(parts),
        (radius, radius),
        2 * radius,
    )


def _maraca(
    n: int,
    group: str,
    colour: str,
    accent: str,
    head: tuple[float, float],
    handle: tuple[float, float],
    detail: str,
) -> Toy:
    """Ellipsoidal head (semi-axes along / across) on a handle (radius, length), lying down.

    The maraca lies along x with the head at +x, tilted so the handle end rests on the table;
    detail: plain / band / dots / knob.
    """
    a, b = head
    r, length = handle
    total = 2 * a + length
    end = 1.8 * r if detail == "knob" else r  # radius of what the handle end rests on
    tilt = math.asin((b - end) / (total - a))  # head centre at height b, handle end at `end`
    ct, st = math.cos(tilt), math.sin(tilt)

    def along(s: float, lift: float = 0.0) -> Vec3:
        """Point at distance ``s`` from the head centre along the (tilted) axis, ``lift`` above."""
        x0 = (total / 2 - a) * ct
        return (x0 - s * ct, 0.0, b - s * st + lift)

    head_euler = (0.0, -tilt, 0.0)
    axis_euler = (0.0, math.pi / 2 - tilt, 0.0)
    parts = [
        Part("mesh", PALETTE[colour], along(0.0), head_euler, mesh=SPHERE_MESH, scale=(a, b, b)),
        Part(
            "cylinder",
            PALETTE[accent],
            along(a + length / 2 - 0.1 * a),
            axis_euler,
            radius=r,
            length=length + 0.2 * a,
        ),
    ]
    if detail == "band":
        parts.append(
            Part(
                "cylinder",
                PALETTE[accent],
                along(0.0),
                axis_euler,
                radius=1.03 * b,
                length=0.3 * a,
            )
        )
    elif detail == "dots":
        for k in range(5):
            s = a * (-0.6 + 0.3 * k)
            parts.append(_sphere(0.22 * b, PALETTE[accent], along(s, 0.92 * b)))
    elif detail == "knob":
        parts.append(_sphere(end, PALETTE[accent], along(a + length)))
    return Toy(
        f"maraca_{n}",
        "maraca",
        group,
        colour,
        accent,
        total,
        detail,
        tuple(parts),
        (total / 2 + end - r, b),
        b + 1.14 * b if detail == "dots" else 2 * b,
    )


def _spray_can(
    n: int,
    group: str,
    colour: str,
    accent: str,
    radius: float,
    body: float,
    detail: str,
    label: str = "",
) -> Toy:
    """Standing cylinder with a cap and a nozzle; detail: plain / label (band in ``label``)."""
    cap = 0.45 * body if detail == "long cap" else 0.28 * body
    nozzle = 0.012
    parts = [
        Part("cylinder", PALETTE[colour], (0.0, 0.0, body / 2), radius=radius, length=body),
        Part(
            "cylinder",
            PALETTE[accent],
            (0.0, 0.0, body + cap / 2),
            radius=0.82 * radius,
            length=cap,
        ),
        Part(
            "box",
            PALETTE[accent],
            (0.35 * radius, 0.0, body + cap + nozzle / 2),
            half_extents=(0.35 * radius, 0.25 * radius, nozzle / 2),
        ),
    ]
    if detail == "label":
        parts.append(
            Part(
                "cylinder",
                PALETTE[label],
                (0.0, 0.0, 0.45 * body),
                radius=1.02 * radius,
                length=0.4 * body,
            )
        )
    height = body + cap + nozzle
    return Toy(
        f"spray_can_{n}",
        "spray_can",
        group,
        colour,
        accent,
        height,
        detail,
        tuple(parts),
        (radius * 1.05, radius * 1.05),
        height,
    )


#: The 24 toys, ordered by category then instance number.
CATALOGUE: tuple[Toy, ...] = (
    _stuffed_toy(1, "data1", "brown", "red", 0.16, "plain"),
    _stuffed_toy(2, "data1", "pink", "blue", 0.14, "scarf"),
    _stuffed_toy(3, "data2", "white", "red", 0.17, "scarf"),
    _stuffed_toy(4, "data2", "yellow", "brown", 0.15, "ears", girth=1.15),
    _stuffed_toy(5, "test", "grey", "green", 0.16, "bow"),
    _stuffed_toy(6, "test", "orange", "purple", 0.13, "scarf", girth=1.1),
    _ball(1, "data1", "white", "black", 0.050, "soccer"),
    _ball(2, "data1", "red", "red", 0.040, "plain"),
    _ball(3, "data2", "blue", "yellow", 0.045, "band"),
    _ball(4, "data2", "white", "white", 0.055, "beach"),
    _ball(5, "test", "orange", "white", 0.048, "band"),
    _ball(6, "test", "green", "yellow", 0.042, "dots"),
    _maraca(1, "data1", "red", "yellow", (0.040, 0.034), (0.010, 0.09), "plain"),
    _maraca(2, "data1", "green", "brown", (0.048, 0.032), (0.011, 0.10), "band"),
    _maraca(3, "data2", "yellow", "red", (0.038, 0.036), (0.012, 0.08), "knob"),
    _maraca(4, "data2", "blue", "white", (0.045, 0.035), (0.010, 0.10), "dots"),
    _maraca(5, "test", "orange", "brown", (0.042, 0.035), (0.011, 0.09), "knob"),
    _maraca(6, "test", "purple", "yellow", (0.046, 0.033), (0.010, 0.11), "band"),
    _spray_can(1, "data1", "blue", "white", 0.030, 0.15, "plain"),
    _spray_can(2, "data1", "red", "black", 0.028, 0.13, "label", "white"),
    _spray_can(3, "data2", "green", "yellow", 0.032, 0.14, "label", "white"),
    _spray_can(4, "data2", "white", "red", 0.026, 0.12, "long cap"),
    _spray_can(5, "test", "yellow", "blue", 0.030, 0.14, "plain"),
    _spray_can(6, "test", "grey", "orange", 0.029, 0.15, "label", "pink"),
)

_BY_ID: dict[str, Toy] = {t.id: t for t in CATALOGUE}


def toy(object_id: str) -> Toy:
    """Return the catalogue entry ``object_id`` (e.g. ``"ball_1"``)."""
    try:
        return _BY_ID[object_id]
    except KeyError:
        raise InputError(f"unknown object id {object_id!r}; known: {sorted(_BY_ID)}") from None


def group_toys(group: str) -> tuple[Toy, ...]:
    """The eight toys of ``group`` (one of :data:`cogarch.names.GROUPS`)."""
    if group not in GROUPS:
        raise InputError(f"unknown group {group!r}; expected one of {GROUPS}")
    return tuple(t for t in CATALOGUE if t.group == group)


def _rotation(euler: Vec3) -> np.ndarray:
    """Rotation matrix of roll/pitch/yaw angles (pybullet convention, R = Rz Ry Rx)."""
    (cr, sr), (cp, sp), (cy, sy) = ((math.cos(a), math.sin(a)) for a in euler)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def _unit_ball_cover() -> np.ndarray:
    """Points whose convex hull contains the unit sphere (a circumscribed polyhedron)."""
    lat = np.radians([-67.5, -22.5, 22.5, 67.5])
    lon = np.radians(np.arange(0, 360, 45))
    pts = [
        (math.cos(a) * math.cos(b), math.cos(a) * math.sin(b), math.sin(a))
        for a in lat
        for b in lon
    ]
    pts += [(0.0, 0.0, 1.0), (0.0, 0.0, -1.0)]
    return np.asarray(pts) * 1.09  # 1 / cos(22.5 deg) covers the facets


def _part_points(part: Part) -> np.ndarray:
    """Points (k, 3) in the part's frame whose convex hull contains the part."""
    if part.kind == "mesh" and part.mesh == TEDDY_MESH:
        corners = np.array(np.meshgrid(*zip(_TEDDY_MIN, _TEDDY_MAX, strict=True)))
        return corners.reshape(3, -1).T * np.asarray(part.scale)
    if part.kind == "mesh":  # the sphere meshes: radius 1 (sphere_smooth) or 0.5 (soccer ball)
        radius = 0.5 if part.mesh == SOCCER_MESH else 1.0
        return _unit_ball_cover() * radius * np.asarray(part.scale)
    if part.kind == "cylinder":
        a = np.radians(np.arange(0, 360, 45))
        r = part.radius * 1.09
        rim = np.column_stack([r * np.cos(a), r * np.sin(a)])
        half = part.length / 2
        return np.vstack([np.column_stack([rim, np.full(8, z)]) for z in (-half, half)])
    corners = np.array(np.meshgrid(*([-1.0, 1.0],) * 3)).reshape(3, -1).T
    return corners * np.asarray(part.half_extents)


@cache
def outline(object_id: str) -> np.ndarray:
    """Points (k, 3) in the toy's frame whose convex hull contains the toy (for layout)."""
    pts = [
        _part_points(part) @ _rotation(part.euler).T + np.asarray(part.position)
        for part in toy(object_id).parts
    ]
    out = np.vstack(pts)
    out.setflags(write=False)
    return out


def _check_catalogue() -> None:
    """Catalogue invariants: 24 unique ids, 2 toys per category in every group."""
    assert len(_BY_ID) == len(CATALOGUE) == 24
    for g in GROUPS:
        for c in CATEGORIES:
            assert sum(t.group == g and t.category == c for t in CATALOGUE) == 2, (g, c)


_check_catalogue()
