"""The 24 toys of the experiment as data (paper §4.1, Fig. 6B; docs/world.md).

Four categories x six instances; groups data1, data2 (learning) and test (generalization), two
instances per category in each. Categories differ in kind of shape; within a category the toys
are built from three base shapes each, and differ in proportions, size, colour and detail:

- stuffed toys: the pybullet_data teddy, duck and bunny meshes, sitting upright;
- balls: a smooth sphere (possibly a little squashed), the panelled soccer-ball mesh, or a
  knobbly sphere covered in bumps;
- maracas: an oval, a round or a pear-shaped head on a handle, lying tilted on the desk;
- spray cans: a can with a cap and a nozzle, a can with a domed top and an actuator, or a slim
  can with a neck and a round cap.

Colours are drawn from one shared palette, so colour alone does not tell the categories apart.
Every test toy differs from every training toy in at least two of shape, size, colour and detail
(:meth:`Toy.differences`), as the paper's test objects were new objects of the same kinds.

Every toy is described in its own frame: origin at the centre of its footprint on the table, z up.
Geometry is given as primitive :class:`Part` records; :mod:`cogarch.tabletop.world.scene` turns
them into pybullet visual shapes. Nothing here imports pybullet.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import cache
from typing import Literal

import numpy as np

from cogarch.errors import InputError
from cogarch.tabletop.names import CATEGORIES, GROUPS

__all__ = [
    "ATTRIBUTES",
    "CATALOGUE",
    "PALETTE",
    "Part",
    "Toy",
    "group_toys",
    "outline",
    "support",
    "toy",
]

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

#: The attributes two toys are compared on (:meth:`Toy.differences`).
ATTRIBUTES = ("shape", "size", "colour", "detail")
_SIZE_STEP = 0.1  # sizes that differ by at least this fraction of the larger one differ

SPHERE_MESH = "sphere_smooth.obj"  # unit sphere (radius 1) from pybullet_data
SOCCER_MESH = "soccerball.obj"  # textured ball of diameter 1 from pybullet_data
TEDDY_MESH = "teddy2_VHACD_CHs.obj"  # teddy, Y up, from pybullet_data
DUCK_MESH = "duck_vhacd.obj"  # duck (convex pieces, soft like a plush), Y up, from pybullet_data
BUNNY_MESH = "bunny.obj"  # bunny, Y up, from pybullet_data
BEACH_TEXTURE = "checker_blue.png"  # pybullet_data texture, wraps a sphere like a beach ball

#: Bounds (low corner, high corner) of the plush meshes in mesh units, read from the OBJ files.
MESH_BOUNDS: dict[str, tuple[Vec3, Vec3]] = {
    TEDDY_MESH: ((0.298, 0.195, 0.009), (1.059, 1.127, 0.637)),
    DUCK_MESH: ((-0.967, 0.094, -0.545), (0.688, 1.641, 0.616)),
    BUNNY_MESH: ((-0.459, -0.667, -0.959), (0.467, 0.777, 1.016)),
}
_ELLIPSOID_MESHES = {SPHERE_MESH: 1.0, SOCCER_MESH: 0.5}  # mesh -> radius in mesh units


@dataclass(frozen=True)
class Part:
    """One primitive visual shape of a toy, posed in the toy's frame.

    ``kind`` is ``"mesh"`` (``mesh`` file from pybullet_data scaled by ``scale``), ``"sphere"``
    (``radius``), ``"cylinder"`` or ``"capsule"`` (``radius``, ``length`` of the straight part
    along its local z) or ``"box"`` (``half_extents``). ``euler`` is the roll/pitch/yaw of the
    part in the toy frame. ``texture`` optionally names a pybullet_data image, multiplied by
    ``rgba``.
    """

    kind: Literal["mesh", "sphere", "cylinder", "capsule", "box"]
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
    """A catalogue entry: identity, ground-truth category, group, appearance and geometry.

    ``shape`` names the toy's base shape (one of three per category), ``size`` its
    characteristic size in metres (height of a standing toy, diameter of a ball, length of a
    maraca), ``colour`` / ``accent`` name :data:`PALETTE` entries (main colour; handle, cap or
    detail colour) and ``detail`` its distinguishing detail. ``footprint`` is the half-length and
    half-width of the toy's footprint along its own x and y axes, ``height`` the top of the toy
    above the table (metres).
    """

    id: str
    category: str
    group: str
    shape: str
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

    def differences(self, other: Toy) -> set[str]:
        """The :data:`ATTRIBUTES` in which two toys differ; sizes differ when they are at least
        10 % apart (of the larger)."""
        out = {a for a in ("shape", "colour", "detail") if getattr(self, a) != getattr(other, a)}
        if abs(self.size - other.size) >= _SIZE_STEP * max(self.size, other.size):
            out.add("size")
        return out


# -- geometry ------------------------------------------------------------------------------


def _rotation(euler: Vec3) -> np.ndarray:
    """Rotation matrix of roll/pitch/yaw angles (pybullet convention, R = Rz Ry Rx)."""
    (cr, sr), (cp, sp), (cy, sy) = ((math.cos(a), math.sin(a)) for a in euler)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def _part_support(part: Part, u: np.ndarray) -> float:
    """``max x . u`` over the points ``x`` of ``part`` (toy frame): its support function."""
    r = _rotation(part.euler)
    centre = float(np.asarray(part.position) @ u)
    local = r.T @ u  # the direction in the part's own frame
    if part.kind == "mesh" and part.mesh in _ELLIPSOID_MESHES:
        radii = _ELLIPSOID_MESHES[part.mesh] * np.asarray(part.scale)
        return centre + float(np.linalg.norm(radii * local))
    if part.kind == "mesh":
        lo, hi = MESH_BOUNDS[part.mesh]
        scale = np.asarray(part.scale)
        return centre + float(
            np.maximum(np.asarray(lo) * scale * local, np.asarray(hi) * scale * local).sum()
        )
    if part.kind == "sphere":
        return centre + part.radius
    if part.kind in ("cylinder", "capsule"):
        along = abs(local[2])
        side = math.sqrt(max(0.0, 1.0 - along**2))
        cap = part.radius if part.kind == "capsule" else part.radius * side
        return centre + part.length / 2 * along + cap
    return centre + float(np.abs(np.asarray(part.half_extents) * local).sum())


def _extents(parts: tuple[Part, ...]) -> tuple[np.ndarray, np.ndarray]:
    """Lowest and highest x, y, z over ``parts``."""
    axes = np.eye(3)
    high = np.array([max(_part_support(p, a) for p in parts) for a in axes])
    low = -np.array([max(_part_support(p, -a) for p in parts) for a in axes])
    return low, high


def _toy(
    object_id: str,
    group: str,
    shape: str,
    colour: str,
    accent: str,
    size: float,
    detail: str,
    parts: list[Part],
) -> Toy:
    """A catalogue entry from its parts, moved so that the toy rests on the table (lowest point
    at z = 0) with its footprint centred on the origin."""
    low, high = _extents(tuple(parts))
    shift = np.array([-(low[0] + high[0]) / 2, -(low[1] + high[1]) / 2, -low[2]])
    moved = tuple(
        replace(p, position=tuple(float(v) for v in np.asarray(p.position) + shift)) for p in parts
    )
    half = (high - low) / 2
    category = object_id.rsplit("_", 1)[0]
    return Toy(
        object_id,
        category,
        group,
        shape,
        colour,
        accent,
        size,
        detail,
        moved,
        (float(half[0]), float(half[1])),
        float(high[2] - low[2]),
    )


def _ellipsoid(radii: Vec3, rgba: RGBA, position: Vec3, euler: Vec3 = (0.0, 0.0, 0.0)) -> Part:
    return Part("mesh", rgba, position, euler, mesh=SPHERE_MESH, scale=radii)


def _ball_part(radius: float, rgba: RGBA, position: Vec3) -> Part:
    return Part("sphere", rgba, position, radius=radius)


def _ring(radius: float, width: float, rgba: RGBA, position: Vec3, euler: Vec3 = (0, 0, 0)) -> Part:
    return Part("cylinder", rgba, position, euler, radius=radius, length=width)


# -- stuffed toys ---------------------------------------------------------------------------


@dataclass(frozen=True)
class _Plush:
    """A plush mesh sitting upright and where its details go, as fractions (x, y, z) of its
    upright bounding box: the centre of the head, the neck (for a scarf) and the back."""

    mesh: str
    head: Vec3
    head_radius: float  # fraction of the height
    neck: Vec3
    neck_radius: float  # fraction of the width
    back: Vec3


_PLUSHES = {
    "teddy": _Plush(
        TEDDY_MESH, (0.5, 0.57, 0.84), 0.16, (0.47, 0.52, 0.56), 0.27, (0.47, 0.95, 0.3)
    ),
    "duck": _Plush(DUCK_MESH, (0.28, 0.5, 0.8), 0.2, (0.3, 0.5, 0.6), 0.26, (0.97, 0.5, 0.5)),
    "bunny": _Plush(BUNNY_MESH, (0.5, 0.22, 0.62), 0.18, (0.5, 0.38, 0.5), 0.3, (0.5, 0.98, 0.3)),
}


def _stuffed_toy(
    n: int,
    group: str,
    shape: str,
    colour: str,
    accent: str,
    height: float,
    detail: str,
    girth: float = 1.0,
) -> Toy:
    """A plush mesh sitting upright, ``height`` tall, widened by ``girth``; detail: plain /
    scarf / bow / ears / hat / tail, in the accent colour."""
    plush = _PLUSHES[shape]
    lo, hi = MESH_BOUNDS[plush.mesh]
    sy = height / (hi[1] - lo[1])
    sx = sz = sy * girth
    # Rotating +90 deg about x maps mesh (x, y, z) to (x, -z, y): y becomes up.
    box_lo = np.array([sx * lo[0], -sz * hi[2], sy * lo[1]])
    box = np.array([sx * (hi[0] - lo[0]), sz * (hi[2] - lo[2]), height])

    def at(f: Vec3, dz: float = 0.0) -> Vec3:
        x, y, z = box_lo + np.asarray(f) * box
        return (float(x), float(y), float(z + dz))

    main, extra = PALETTE[colour], PALETTE[accent]
    parts = [
        Part(
            "mesh",
            main,
            (0.0, 0.0, 0.0),
            (math.pi / 2, 0.0, 0.0),
            mesh=plush.mesh,
            scale=(sx, sy, sz),
        )
    ]
    head_r = plush.head_radius * height
    crown = at(plush.head, 0.9 * head_r)
    if detail == "scarf":
        parts.append(_ring(plush.neck_radius * box[0], 0.07 * height, extra, at(plush.neck)))
    elif detail == "bow":
        for side in (-1.0, 1.0):
            parts.append(
                _ball_part(
                    0.05 * height, extra, (crown[0] + side * 0.05 * height, crown[1], crown[2])
                )
            )
    elif detail == "ears":
        for side in (-1.0, 1.0):
            c = at(plush.head, 0.6 * head_r)
            parts.append(_ball_part(0.4 * head_r, extra, (c[0] + side * 0.8 * head_r, c[1], c[2])))
    elif detail == "hat":
        parts.append(_ring(0.55 * head_r, 0.12 * height, extra, (crown[0], crown[1], crown[2])))
    elif detail == "tail":
        parts.append(_ball_part(0.09 * height, extra, at(plush.back)))
    return _toy(f"stuffed_toy_{n}", group, shape, colour, accent, height, detail, parts)


# -- balls ------------------------------------------------------------------------------------


def _fibonacci(n: int, lowest: float) -> np.ndarray:
    """``n`` unit vectors spread evenly over the sphere above the polar angle ``lowest`` (z)."""
    k = np.arange(n) + 0.5
    z = 1.0 - k / n * (1.0 - lowest)
    ring = np.sqrt(1.0 - z**2)
    a = math.pi * (3.0 - math.sqrt(5.0)) * k
    return np.column_stack([ring * np.cos(a), ring * np.sin(a), z])


def _ball(
    n: int,
    group: str,
    shape: str,
    colour: str,
    accent: str,
    diameter: float,
    detail: str,
    squash: float = 1.0,
) -> Toy:
    """A ball ``diameter`` across: ``smooth`` (a sphere, flattened to ``squash`` of its height),
    ``panelled`` (the soccer-ball mesh) or ``knobbly`` (a sphere covered in bumps); detail:
    plain / band / stripes / dots / beach / two-tone (bumps in the accent colour)."""
    r = diameter / 2
    rz = r * squash
    centre = (0.0, 0.0, rz)
    main, extra = PALETTE[colour], PALETTE[accent]
    if shape == "panelled":
        parts = [Part("mesh", main, centre, mesh=SOCCER_MESH, scale=(diameter,) * 3)]
    else:
        texture = BEACH_TEXTURE if detail == "beach" else None
        parts = [Part("mesh", main, centre, mesh=SPHERE_MESH, scale=(r, r, rz), texture=texture)]
    if shape == "knobbly":
        bump = PALETTE[accent] if detail == "two-tone" else main
        for u in _fibonacci(24, -0.7):
            parts.append(_ball_part(0.2 * r, bump, tuple(np.asarray(centre) + 0.92 * r * u)))
    if detail == "band":
        parts.append(_ring(1.02 * r, 0.3 * rz, extra, centre))
    elif detail == "stripes":
        for lat in (-0.45, 0.0, 0.45):
            h = rz * math.sin(lat)
            parts.append(_ring(1.02 * r * math.cos(lat), 0.1 * rz, extra, (0.0, 0.0, rz + h)))
    elif detail == "dots":
        for u in _fibonacci(7, 0.2):
            parts.append(_ball_part(0.22 * r, extra, tuple(np.asarray(centre) + 0.9 * r * u)))
    return _toy(f"ball_{n}", group, shape, colour, accent, diameter, detail, parts)


# -- maracas ----------------------------------------------------------------------------------


def _maraca(
    n: int,
    group: str,
    shape: str,
    colour: str,
    accent: str,
    length: float,
    detail: str,
    head: float = 0.035,
    handle: float = 0.010,
) -> Toy:
    """A maraca ``length`` long lying on its side, head at +x, tilted so that the head and the
    handle's end rest on the table. The head (half-height ``head``) is ``oval`` (an ellipsoid
    1.25 times as long as high), ``round`` (a sphere) or ``pear``-shaped (a sphere and a smaller
    one towards the handle); the handle is a cylinder of radius ``handle``, a capsule for the
    pear. Detail: plain / band / dots / knob / grip, in the accent colour (also the handle's)."""
    b = head
    a = {"oval": 1.25 * b, "round": b, "pear": b}[shape]  # half-length of the head
    neck = 0.6 * b if shape == "pear" else 0.0  # the pear's smaller sphere, towards the handle
    end = 1.8 * handle if detail == "knob" else handle  # radius of what the handle end rests on
    stick = length - 2 * a - neck  # handle length beyond the head
    reach = a + neck + stick  # head centre -> handle end centre
    tilt = math.asin((b - end) / reach)  # head centre at height b, handle end at `end`
    ct, st = math.cos(tilt), math.sin(tilt)

    def along(s: float, lift: float = 0.0) -> Vec3:
        """Point at distance ``s`` from the head centre along the (tilted) axis, ``lift`` above."""
        return (-s * ct, 0.0, b - s * st + lift)

    axis = (0.0, math.pi / 2 - tilt, 0.0)
    main, extra = PALETTE[colour], PALETTE[accent]
    parts = [_ellipsoid((a, b, b), main, along(0.0), (0.0, -tilt, 0.0))]
    if shape == "pear":
        parts.append(_ellipsoid((0.75 * b,) * 3, main, along(a + 0.2 * b)))
    kind: Literal["cylinder", "capsule"] = "capsule" if shape == "pear" else "cylinder"
    parts.append(
        Part(
            kind,
            extra,
            along(a + neck + stick / 2 - 0.1 * a),
            axis,
            radius=handle,
            length=stick + 0.2 * a,
        )
    )
    if detail == "band":
        parts.append(_ring(1.03 * b, 0.3 * a, extra, along(0.0), axis))
    elif detail == "dots":
        for k in range(5):
            parts.append(_ball_part(0.2 * b, extra, along(a * (-0.6 + 0.3 * k), 0.92 * b)))
    elif detail == "knob":
        parts.append(_ball_part(end, extra, along(reach)))
    elif detail == "grip":
        for k in range(3):
            parts.append(_ring(1.5 * handle, 0.012, main, along(reach - 0.02 - 0.02 * k), axis))
    return _toy(f"maraca_{n}", group, shape, colour, accent, length, detail, parts)


# -- spray cans -------------------------------------------------------------------------------


def _spray_can(
    n: int,
    group: str,
    shape: str,
    colour: str,
    accent: str,
    height: float,
    detail: str,
    radius: float = 0.03,
    label: str = "white",
) -> Toy:
    """A standing spray can ``height`` tall: ``capped`` (cylinder, cylindrical cap, nozzle),
    ``domed`` (cylinder, domed shoulder, valve and actuator) or ``slim`` (a slim cylinder, a
    neck and a round cap). Detail: plain / label (a band of colour ``label``) / long cap /
    stripes (two thin bands of ``label``)."""
    main, extra = PALETTE[colour], PALETTE[accent]
    nozzle = 0.012
    if shape == "capped":
        cap = (0.42 if detail == "long cap" else 0.26) * height
        body = height - cap - nozzle
        parts = [
            Part("cylinder", main, (0.0, 0.0, body / 2), radius=radius, length=body),
            Part("cylinder", extra, (0.0, 0.0, body + cap / 2), radius=0.82 * radius, length=cap),
            Part(
                "box",
                extra,
                (0.35 * radius, 0.0, body + cap + nozzle / 2),
                half_extents=(0.35 * radius, 0.25 * radius, nozzle / 2),
            ),
        ]
    elif shape == "domed":
        dome = 0.45 * radius
        valve = 0.06 * height
        body = height - dome - valve - nozzle
        parts = [
            Part("cylinder", main, (0.0, 0.0, body / 2), radius=radius, length=body),
            _ellipsoid((radius, radius, dome), main, (0.0, 0.0, body)),
            Part(
                "cylinder",
                extra,
                (0.0, 0.0, body + dome + valve / 2 - 0.004),
                radius=0.3 * radius,
                length=valve,
            ),
            Part(
                "box",
                extra,
                (0.2 * radius, 0.0, body + dome + valve + nozzle / 2 - 0.004),
                half_extents=(0.45 * radius, 0.3 * radius, nozzle / 2),
            ),
        ]
    else:  # slim
        r = 0.75 * radius
        neck_h, cap_r = 0.1 * height, 0.6 * r
        body = height - neck_h - cap_r
        parts = [
            Part("cylinder", main, (0.0, 0.0, body / 2), radius=r, length=body),
            Part("cylinder", main, (0.0, 0.0, body + neck_h / 2), radius=0.55 * r, length=neck_h),
            _ball_part(cap_r, extra, (0.0, 0.0, body + neck_h)),
        ]
    body_r = parts[0].radius
    if detail == "label":
        parts.append(_ring(1.02 * body_r, 0.4 * body, PALETTE[label], (0.0, 0.0, 0.45 * body)))
    elif detail == "stripes":
        for z in (0.3, 0.6):
            parts.append(_ring(1.02 * body_r, 0.06 * body, PALETTE[label], (0.0, 0.0, z * body)))
    return _toy(f"spray_can_{n}", group, shape, colour, accent, height, detail, parts)


#: The 24 toys, ordered by category then instance number.
CATALOGUE: tuple[Toy, ...] = (
    _stuffed_toy(1, "data1", "teddy", "brown", "red", 0.16, "plain"),
    _stuffed_toy(2, "data1", "bunny", "white", "pink", 0.12, "bow"),
    _stuffed_toy(3, "data2", "duck", "yellow", "red", 0.13, "scarf"),
    _stuffed_toy(4, "data2", "teddy", "pink", "blue", 0.14, "scarf", girth=1.1),
    _stuffed_toy(5, "test", "duck", "orange", "blue", 0.16, "hat"),
    _stuffed_toy(6, "test", "bunny", "grey", "white", 0.14, "tail"),
    _ball(1, "data1", "panelled", "white", "black", 0.10, "plain"),
    _ball(2, "data1", "smooth", "red", "red", 0.08, "plain", squash=0.9),
    _ball(3, "data2", "knobbly", "blue", "blue", 0.09, "plain"),
    _ball(4, "data2", "smooth", "white", "white", 0.11, "beach"),
    _ball(5, "test", "panelled", "yellow", "red", 0.084, "band"),
    _ball(6, "test", "knobbly", "green", "yellow", 0.076, "two-tone"),
    _maraca(1, "data1", "oval", "red", "yellow", 0.17, "plain"),
    _maraca(2, "data1", "round", "green", "brown", 0.19, "band", head=0.033),
    _maraca(3, "data2", "pear", "yellow", "red", 0.16, "knob", head=0.032),
    _maraca(4, "data2", "oval", "blue", "white", 0.20, "dots", head=0.036),
    _maraca(5, "test", "round", "orange", "brown", 0.17, "dots", head=0.036),
    _maraca(6, "test", "pear", "purple", "yellow", 0.21, "grip", head=0.034, handle=0.011),
    _spray_can(1, "data1", "capped", "blue", "white", 0.15, "plain"),
    _spray_can(2, "data1", "domed", "red", "black", 0.13, "label", radius=0.032),
    _spray_can(3, "data2", "slim", "green", "yellow", 0.17, "plain"),
    _spray_can(4, "data2", "capped", "white", "red", 0.12, "long cap", radius=0.027),
    _spray_can(5, "test", "domed", "yellow", "blue", 0.16, "plain", radius=0.03),
    _spray_can(6, "test", "slim", "grey", "orange", 0.14, "label", label="pink"),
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


def support(object_id: str, direction: np.ndarray) -> float:
    """``max x . direction`` over the points ``x`` of the toy (its frame): how far the toy
    reaches along ``direction`` (exact for spheres, cylinders, capsules and boxes; the
    bounding box for the plush meshes)."""
    u = np.asarray(direction, dtype=np.float64)
    return max(_part_support(p, u) for p in toy(object_id).parts)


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
    if part.kind == "mesh" and part.mesh in MESH_BOUNDS:
        corners = np.array(np.meshgrid(*zip(*MESH_BOUNDS[part.mesh], strict=True)))
        return corners.reshape(3, -1).T * np.asarray(part.scale)
    if part.kind == "mesh":
        return _unit_ball_cover() * _ELLIPSOID_MESHES[part.mesh] * np.asarray(part.scale)
    if part.kind == "sphere":
        return _unit_ball_cover() * part.radius
    if part.kind in ("cylinder", "capsule"):
        a = np.radians(np.arange(0, 360, 45))
        r = part.radius * 1.09
        rim = np.column_stack([r * np.cos(a), r * np.sin(a)])
        half = part.length / 2 + (part.radius if part.kind == "capsule" else 0.0)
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
    """Catalogue invariants: 24 unique ids, 2 toys per category in every group, 3 shapes per
    category."""
    assert len(_BY_ID) == len(CATALOGUE) == 24
    for g in GROUPS:
        for c in CATEGORIES:
            assert sum(t.group == g and t.category == c for t in CATALOGUE) == 2, (g, c)
    for c in CATEGORIES:
        assert len({t.shape for t in CATALOGUE if t.category == c}) >= 3, c


_check_catalogue()
