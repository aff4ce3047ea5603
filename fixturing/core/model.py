"""Data classes shared by every stage of the pipeline.

All coordinates are global, in millimetres; masses in kilograms; forces in
newtons.  Nothing here knows about FreeCAD: the CAD adapter fills these
classes from a document, tests fill them by hand.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import InputError
from .friction import FrictionSettings, coefficient


def _vec3(value, what: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float).reshape(-1)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise InputError(f"{what} must be three finite numbers, got {value!r}")
    return arr


def _unit(value, what: str) -> np.ndarray:
    arr = _vec3(value, what)
    norm = float(np.linalg.norm(arr))
    if norm < 1e-12:
        raise InputError(f"{what} has zero length")
    return arr / norm


@dataclass
class PlanarFace:
    """A planar face as polygons in its own plane.

    Parameters
    ----------
    index : int
        Zero-based face index in its solid (``Face{index+1}`` in FreeCAD).
    origin : (3,) array
        A point of the plane.
    normal : (3,) array
        Outward unit normal of the face (pointing out of the material).
    e1, e2 : (3,) arrays
        Orthonormal in-plane axes with ``e1 x e2 = normal``.
    outer : (k, 2) array
        Outer boundary in plane coordinates ``(s, t)``, counter-clockwise.
    holes : list of (k, 2) arrays
        Inner boundaries.
    """

    index: int
    origin: np.ndarray
    normal: np.ndarray
    e1: np.ndarray
    e2: np.ndarray
    outer: np.ndarray
    holes: list[np.ndarray] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.origin = _vec3(self.origin, f"Face{self.index + 1} origin")
        self.normal = _unit(self.normal, f"Face{self.index + 1} normal")
        self.e1 = _unit(self.e1, f"Face{self.index + 1} e1")
        self.e2 = np.cross(self.normal, self.e1)
        self.outer = np.asarray(self.outer, dtype=float).reshape(-1, 2)
        self.holes = [np.asarray(h, dtype=float).reshape(-1, 2) for h in self.holes]
        if len(self.outer) < 3 or not np.all(np.isfinite(self.outer)):
            raise InputError(f"Face{self.index + 1}: boundary needs three finite points")

    @property
    def name(self) -> str:
        """FreeCAD sub-element name, e.g. ``Face3``."""
        return f"Face{self.index + 1}"

    def to_plane(self, points: np.ndarray) -> np.ndarray:
        """Project global points (n, 3) to plane coordinates (n, 2)."""
        d = np.atleast_2d(points) - self.origin
        return np.column_stack((d @ self.e1, d @ self.e2))

    def to_global(self, st: np.ndarray) -> np.ndarray:
        """Map plane coordinates (n, 2) to global points (n, 3)."""
        st = np.atleast_2d(st)
        return self.origin + st[:, :1] * self.e1 + st[:, 1:2] * self.e2

    def vertices3d(self) -> np.ndarray:
        """Outer boundary as global points (k, 3)."""
        return self.to_global(self.outer)


@dataclass
class CurvedFace:
    """A non-planar face, described by samples and, where known, its surface.

    Parameters
    ----------
    index : int
        Zero-based face index in its solid.
    kind : str
        ``"cylinder"``, ``"sphere"``, ``"cone"`` or ``"other"``.
    points : (k, 3) array
        Sample points on the face.
    normals : (k, 3) array
        Outward unit normals at the samples.
    axis_point, axis_dir : (3,) arrays, optional
        For cylinders and cones: a point on the axis and its direction.
    radius : float
        Cylinder or sphere radius (0 when not applicable).
    center : (3,) array, optional
        Sphere centre.
    axial_range : (2,) array, optional
        Cylinders and cones: extent of the face along the axis, as
        ``(t0, t1)`` with ``axis_point + t * axis_dir``, from its boundary
        (samples do not reach the boundary).
    """

    index: int
    kind: str
    points: np.ndarray
    normals: np.ndarray
    axis_point: np.ndarray | None = None
    axis_dir: np.ndarray | None = None
    radius: float = 0.0
    center: np.ndarray | None = None
    axial_range: np.ndarray | None = None

    def __post_init__(self) -> None:
        self.points = np.asarray(self.points, dtype=float).reshape(-1, 3)
        self.normals = np.asarray(self.normals, dtype=float).reshape(-1, 3)
        if self.points.shape != self.normals.shape:
            raise InputError(f"Face{self.index + 1}: points and normals differ in shape")
        if self.axis_dir is not None:
            self.axis_dir = _unit(self.axis_dir, f"Face{self.index + 1} axis")
            self.axis_point = _vec3(self.axis_point, f"Face{self.index + 1} axis point")
        if self.center is not None:
            self.center = _vec3(self.center, f"Face{self.index + 1} centre")

    @property
    def name(self) -> str:
        """FreeCAD sub-element name, e.g. ``Face3``."""
        return f"Face{self.index + 1}"


@dataclass
class Edge:
    """A straight edge of a solid with the outward normals of its two faces.

    Parameters
    ----------
    a, b : (3,) arrays
        End points.
    face_normals : (m, 3) array
        Outward normals of the faces that meet at the edge (usually two).
    """

    a: np.ndarray
    b: np.ndarray
    face_normals: np.ndarray

    def __post_init__(self) -> None:
        self.a = _vec3(self.a, "edge start")
        self.b = _vec3(self.b, "edge end")
        self.face_normals = np.asarray(self.face_normals, dtype=float).reshape(-1, 3)


@dataclass
class Part:
    """One rigid solid of the assembly.

    Parameters
    ----------
    name : str
        Unique key: the document object's Name, with a ``#k`` suffix when one
        object yields several solids (compounds, link arrays).
    label : str
        The user-visible label.
    fixed : bool
        True for parts that do not move (table, base plate).
    mass : float
        Mass in kg (> 0 for movable parts).
    com : (3,) array
        Centre of mass in mm.
    bbox : (6,) array
        ``xmin, ymin, zmin, xmax, ymax, zmax`` in mm.
    planar_faces, curved_faces : lists
        Face data (see :class:`PlanarFace`, :class:`CurvedFace`).
    vertices : (v, 3) array
        Vertices of the solid.
    vertex_edges : list of (k, 3) arrays
        For each vertex, unit directions of the edges leaving it.
    edges : list of Edge
        Straight edges (for edge-on-edge contacts).
    volume : float
        Volume in mm^3.
    object_name : str
        Name of the document object the solid came from.
    subpath : str
        Path of containers/links leading to the object (for selection).
    friction : float or None
        The part's own coefficient of friction (its ``Friction`` property);
        ``None`` uses the analysis default.  A contact between two parts
        takes the smaller of their coefficients.
    fixed_by : str
        Why the part is fixed, in words, for messages ("Fixed property",
        "grounded joint GroundedJoint", "--fixed"); "" when not known.
    """

    name: str
    label: str
    fixed: bool
    mass: float
    com: np.ndarray
    bbox: np.ndarray
    planar_faces: list[PlanarFace] = field(default_factory=list)
    curved_faces: list[CurvedFace] = field(default_factory=list)
    vertices: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    vertex_edges: list[np.ndarray] = field(default_factory=list)
    edges: list[Edge] = field(default_factory=list)
    volume: float = 0.0
    object_name: str = ""
    subpath: str = ""
    friction: float | None = None
    fixed_by: str = ""

    def __post_init__(self) -> None:
        if self.friction is not None:
            self.friction = coefficient(self.friction, f"Friction of {self.label or self.name}")
        self.com = _vec3(self.com, f"centre of mass of {self.label or self.name}")
        self.bbox = np.asarray(self.bbox, dtype=float).reshape(6)
        self.vertices = np.asarray(self.vertices, dtype=float).reshape(-1, 3)
        if not np.all(np.isfinite(self.bbox)) or not np.all(np.isfinite(self.vertices)):
            raise InputError(f"{self.display}: placement or geometry is not finite (NaN?)")
        if not self.fixed and not (np.isfinite(self.mass) and self.mass > 0):
            raise InputError(f"{self.display}: mass must be positive, got {self.mass!r} kg")
        if not self.object_name:
            self.object_name = self.name.split("#")[0]

    @property
    def display(self) -> str:
        """Name for messages: ``Label (Name)``."""
        if self.label and self.label != self.name:
            return f"{self.label} ({self.name})"
        return self.name

    @property
    def size(self) -> float:
        """Size in mm: twice the largest distance from the centre of mass to the part.

        Unlike a bounding-box diagonal it does not change when the part is
        turned, so scales, clearances and disturbances do not depend on the
        frame.  Measured over vertices, face boundaries and curved-face
        samples; the bounding box is used when there is no geometry.
        """
        cached = getattr(self, "_size_cache", None)
        if cached is not None:
            return cached
        pts = [self.vertices] + [f.vertices3d() for f in self.planar_faces]
        pts += [cf.points for cf in self.curved_faces]
        pts = [p for p in pts if len(p)]
        if pts:
            value = 2.0 * float(np.max(np.linalg.norm(np.vstack(pts) - self.com, axis=1)))
        else:
            value = float(np.linalg.norm(self.bbox[3:] - self.bbox[:3]))
        object.__setattr__(self, "_size_cache", value)
        return value

    def face_by_name(self, name: str) -> PlanarFace | CurvedFace | None:
        """Return the face called ``FaceN`` or None."""
        for face in [*self.planar_faces, *self.curved_faces]:
            if face.name == name:
                return face
        return None


@dataclass
class Contact:
    """A contact patch between two parts, as points sharing one normal.

    Parameters
    ----------
    a, b : int
        Indices of the two parts.  ``normal`` points *into* part ``a``
        (the force of ``b`` on ``a`` acts along ``normal``).
    points : (k, 3) array
        Contact points (vertices of the patch's convex hull) in mm.
    normal : (3,) array
        Unit normal pointing into part ``a``.
    kind : str
        ``"face"``, ``"edge"``, ``"vertex"``, ``"line"``, ``"curved"``,
        ``"fixel"``.
    face_a, face_b : str
        Sub-element names involved, when known.
    """

    a: int
    b: int
    points: np.ndarray
    normal: np.ndarray
    kind: str = "face"
    face_a: str = ""
    face_b: str = ""

    def __post_init__(self) -> None:
        self.points = np.asarray(self.points, dtype=float).reshape(-1, 3)
        self.normal = _unit(self.normal, "contact normal")


@dataclass
class Assembly:
    """Parts plus the physical settings of one analysis.

    Parameters
    ----------
    parts : list of Part
    gravity : (3,) array
        Gravitational acceleration in m/s^2 (default ``(0, 0, -9.81)``).
    friction : FrictionSettings
        Default coefficients and the cone approximation; the default is
        frictionless.  Parts' own ``friction`` values take precedence.
    """

    parts: list[Part]
    gravity: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, -9.80665]))
    friction: FrictionSettings = field(default_factory=FrictionSettings)

    def __post_init__(self) -> None:
        self.gravity = _vec3(self.gravity, "gravity")
        if float(np.linalg.norm(self.gravity)) == 0.0:
            raise InputError("gravity must not be zero (it is what the parts have to stand against)")
        names = [p.name for p in self.parts]
        if len(set(names)) != len(names):
            dup = sorted({n for n in names if names.count(n) > 1})
            raise InputError(f"duplicate part names: {', '.join(dup)}")

    @property
    def frictionless(self) -> bool:
        """True when no contact of the assembly (fixels included) has friction."""
        return self.friction.frictionless and not any(p.friction for p in self.parts)

    @property
    def movable(self) -> list[int]:
        """Indices of the parts that can move."""
        return [i for i, p in enumerate(self.parts) if not p.fixed]

    @property
    def size(self) -> float:
        """Diagonal of the whole model's bounding box in mm."""
        if not self.parts:
            return 0.0
        boxes = np.array([p.bbox for p in self.parts])
        return float(np.linalg.norm(boxes[:, 3:].max(0) - boxes[:, :3].min(0)))

    def index(self, key: str) -> int:
        """Index of the part whose name, object name or label is ``key``."""
        for i, p in enumerate(self.parts):
            if key in (p.name, p.label):
                return i
        for i, p in enumerate(self.parts):
            if key == p.object_name:
                return i
        raise InputError(f"no part named {key!r}")
