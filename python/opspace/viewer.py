"""3D viewer for opspace robots, built on meshcat.

Two ways to look at a robot:

* ``show(robot, q)`` starts a meshcat server on this machine, prints its URL
  (and opens a browser unless ``open=False``) and draws the robot at ``q``.
  The returned :class:`Viewer` can be updated with ``display(q)`` or
  ``play(t, Q)``.
* ``animate(robot, t, Q, out_html="robot.html")`` writes a self-contained HTML
  file: the meshcat viewer (three.js included) and the animation, with no
  server and no network needed to open it. ``snapshot(robot, q, out_html)``
  writes one pose the same way.

What is drawn:

* the robot's visuals (``robot.visuals``): boxes, cylinders, spheres and mesh
  files (STL, DAE, OBJ), each placed by its origin in its frame; a URDF
  colour (rgba) where given, else the mesh file's own colours (DAE) or a
  neutral grey;
* for a robot with no visuals (the built-in models), a skeleton: a cylinder
  from each joint to the next joint and to each other frame of the same body,
  and a sphere at each moving joint, so that every robot is visible.

The offline files are made by meshcat's own ``Visualizer`` and its
``static_html()``, fed by an in-process recording window instead of the zmq
server, so writing an HTML file needs no sockets and no subprocess.

Conventions: URDF cylinders have their axis along z, meshcat's along y; the
viewer turns them. Poses come from ``robot.frame_poses(q)``; the viewer
computes no kinematics of its own.
"""

from __future__ import annotations

import math
import os
import warnings
from dataclasses import dataclass, field

import numpy as np

__all__ = [
    "Viewer",
    "show",
    "animate",
    "snapshot",
    "kinematic_tree",
    "Body",
    "ROBOT_COLOR",
    "JOINT_COLOR",
]

#: Colour of the skeleton's links (and the default for visuals in a test
#: scene): an orange that appears nowhere else in meshcat's scene.
ROBOT_COLOR = (0.93, 0.45, 0.10)
#: Colour of the skeleton's joint spheres.
JOINT_COLOR = (0.22, 0.24, 0.28)
#: Colour of visuals that have neither a URDF colour nor colours of their own.
DEFAULT_VISUAL_COLOR = (0.70, 0.70, 0.72)

_ROOT = "opspace"


def _require_meshcat():
    try:
        with warnings.catch_warnings():
            # meshcat 0.3 imports zmq.eventloop.ioloop, deprecated by pyzmq
            warnings.simplefilter("ignore", DeprecationWarning)
            import meshcat  # noqa: F401
            import meshcat.geometry  # noqa: F401
            import meshcat.servers.zmqserver  # noqa: F401
    except ImportError as e:  # pragma: no cover - exercised only without the extra
        raise ImportError(
            "the opspace viewer needs meshcat: pip install 'opspace[viewer]' (or pip install meshcat)"
        ) from e
    import meshcat
    return meshcat


# --------------------------------------------------------------------------
# Kinematic tree, from the core's robot.tree
# --------------------------------------------------------------------------

@dataclass
class Body:
    """A rigid group of frames: the frames that move together.

    ``joint`` is the moving joint whose motion created the body and ``kind``
    its kind ("revolute", "prismatic", "floating", ...; ``None`` when
    recovered from poses); both ``None`` for the root (the frames fixed to
    the world). ``frames`` are indices into ``robot.frame_names``, ``parent``
    the index of the parent body in the list (``None`` for the root),
    ``anchor`` the frame at the body's joint (the joint frame), or the body's
    first frame (-1: the world origin, for an empty root).
    """

    index: int
    joint: str | None
    frames: list[int]
    parent: int | None
    anchor: int
    kind: str | None = None
    children: list[int] = field(default_factory=list)


def kinematic_tree(robot) -> list[Body]:
    """The tree of rigid bodies of a robot, the root first, parents before children,
    read from the core's ``robot.tree`` (joint, kind, parent link, child link)
    and ``robot.frames`` (name, kind, body link)."""
    names = list(robot.frame_names)
    frames = list(robot.frames)  # (name, kind, body link or "world")
    tree = list(robot.tree)  # (joint, kind, parent link, child link)
    body_of_link = {"world": 0}
    bodies = [Body(index=0, joint=None, frames=[], parent=None, anchor=-1)]
    for joint, kind, parent, child in tree:
        b = Body(index=len(bodies), joint=joint, frames=[], parent=body_of_link[parent], anchor=-1, kind=kind)
        body_of_link[child] = b.index
        bodies[b.parent].children.append(b.index)
        bodies.append(b)
    joint_frame = {}
    for i, (name, kind, body) in enumerate(frames):
        b = bodies[body_of_link[body]]
        b.frames.append(i)
        if kind == "joint":
            joint_frame[(b.index, name)] = i
    for b in bodies:
        if b.joint is not None and (b.index, b.joint) in joint_frame:
            b.anchor = joint_frame[(b.index, b.joint)]
        elif b.frames:
            b.anchor = b.frames[0]
    assert len(names) == len(frames)
    return bodies


# --------------------------------------------------------------------------
# Scene description (independent of meshcat, so it can be checked)
# --------------------------------------------------------------------------

def _rot_y_to(u: np.ndarray) -> np.ndarray:
    """The smallest rotation that takes the y axis to the unit vector u."""
    y = np.array([0.0, 1.0, 0.0])
    c = float(y @ u)
    if c < -1.0 + 1e-12:
        return np.diag([1.0, -1.0, -1.0])  # half a turn about x
    v = np.cross(y, u)
    vx = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
    return np.eye(3) + vx + vx @ vx / (1.0 + c)


def _segment_transform(pa: np.ndarray, pb: np.ndarray):
    """Placement (4x4, no scale) and length of a unit cylinder (meshcat's: axis y,
    centred) stretched from pa to pb."""
    d = pb - pa
    L = float(np.linalg.norm(d))
    M = np.eye(4)
    M[:3, :3] = _rot_y_to(d / L) if L > 1e-12 else np.eye(3)
    M[:3, 3] = 0.5 * (pa + pb)
    return M, L


#: Turns meshcat's cylinder (axis y) into a URDF cylinder (axis z): a quarter
#: turn about x takes y to z.
CYLINDER_Y_TO_Z = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, -1.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]])


@dataclass
class _Visual:
    frame: int
    local: np.ndarray  # placement of the geometry in the frame, meshcat conventions applied
    kind: str
    spec: dict


class RobotScene:
    """What the viewer draws for a robot, and where, as plain numbers.

    ``style``: "auto" (visuals if the robot has any, else the skeleton),
    "visuals" or "skeleton". ``color``: an (r, g, b[, a]) that overrides
    every colour.
    """

    def __init__(self, robot, style: str = "auto", color=None):
        if style not in ("auto", "visuals", "skeleton"):
            raise ValueError(f"style must be 'auto', 'visuals' or 'skeleton', not {style!r}")
        self.robot = robot
        self.frame_names = list(robot.frame_names)
        self.nframes = len(self.frame_names)
        self.color = None if color is None else tuple(float(c) for c in color)
        raw = list(getattr(robot, "visuals", None) or [])
        if style == "auto":
            style = "visuals" if raw else "skeleton"
        self.style = style
        self.visuals: list[_Visual] = []
        self.segments: list[tuple[int, int]] = []
        self.joints: list[int] = []
        self.radius = 0.02
        q0 = np.asarray(robot.neutral(), dtype=float)
        self._P0 = self.poses(q0)
        if style == "visuals":
            self._build_visuals(raw)
        else:
            self._build_skeleton()

    # -- geometry --------------------------------------------------------
    def poses(self, q) -> np.ndarray:
        return np.asarray(self.robot.frame_poses(np.asarray(q, dtype=float)), dtype=float).reshape(self.nframes, 4, 4)

    def _build_visuals(self, raw):
        index = {n: i for i, n in enumerate(self.frame_names)}
        for v in raw:
            fname = v["frame"]
            if fname not in index:
                raise ValueError(f"visual attached to unknown frame {fname!r}")
            local = np.asarray(v.get("origin", np.eye(4)), dtype=float).reshape(4, 4).copy()
            kind = v["type"]
            if kind == "cylinder":
                local = local @ CYLINDER_Y_TO_Z
            elif kind == "mesh":
                scale = np.asarray(v.get("scale") if v.get("scale") is not None else (1.0, 1.0, 1.0), dtype=float)
                local = local @ np.diag([scale[0], scale[1], scale[2], 1.0])
            elif kind not in ("box", "sphere"):
                warnings.warn(f"opspace.viewer: visual of unknown type {kind!r} on frame {fname!r} skipped")
                continue
            self.visuals.append(_Visual(index[fname], local, kind, dict(v)))
        origins = self._P0[:, :3, 3]
        span = float(np.max(np.linalg.norm(origins - origins[0], axis=1))) if len(origins) else 1.0
        self.span = max(span, 0.1)
        # points bounding each visual, in its frame, for placing the camera
        self._bounds = [(v.frame, _visual_points(v)) for v in self.visuals]

    def _build_skeleton(self):
        bodies = kinematic_tree(self.robot)
        # The neutral pose can be special (links folded onto each other); decide
        # lengths at a generic configuration.
        P = self.poses(self.robot.random_configuration(seed=12345))
        pos = P[:, :3, 3]

        def p(i):
            return np.zeros(3) if i < 0 else pos[i]

        span = float(np.max(np.linalg.norm(pos - pos[0], axis=1))) if len(pos) else 1.0
        self.span = max(span, 0.1)
        eps = 1e-6 * self.span
        self.radius = min(max(0.02 * self.span, 0.004), 0.05)
        seen: list[tuple[np.ndarray, np.ndarray]] = []

        def add(a, b):
            pa, pb = p(a), p(b)
            if np.linalg.norm(pb - pa) <= eps:
                return
            for qa, qb in seen:
                if (np.linalg.norm(qa - pa) <= eps and np.linalg.norm(qb - pb) <= eps) or (
                    np.linalg.norm(qa - pb) <= eps and np.linalg.norm(qb - pa) <= eps
                ):
                    return
            seen.append((pa, pb))
            self.segments.append((a, b))

        for b in bodies:
            if b.parent is not None:
                if b.kind != "floating":  # no stick from the world origin to a floating base
                    add(bodies[b.parent].anchor, b.anchor)
                if b.anchor >= 0:
                    self.joints.append(b.anchor)
            for f in b.frames:
                if f != b.anchor:
                    add(b.anchor, f)
        if not self.segments and not self.joints:
            # a robot with no moving joint and one point: still show something
            self.joints.append(0)

    # -- placements ------------------------------------------------------
    def frame_nodes(self) -> list[int]:
        """The frames that carry visuals."""
        return sorted({v.frame for v in self.visuals})

    def placements(self, q):
        """Placement of every animated node at q: a dict path -> (4x4, scale3)."""
        P = self.poses(q)
        out = {}
        for f in self.frame_nodes():
            out[self.frame_path(f)] = (P[f], (1.0, 1.0, 1.0))
        pos = P[:, :3, 3]
        for k, (a, b) in enumerate(self.segments):
            pa = np.zeros(3) if a < 0 else pos[a]
            pb = np.zeros(3) if b < 0 else pos[b]
            M, L = _segment_transform(pa, pb)
            out[self.segment_path(k)] = (M, (1.0, max(L, 1e-9), 1.0))
        for k, f in enumerate(self.joints):
            M = np.eye(4)
            M[:3, :3] = P[f, :3, :3]
            M[:3, 3] = pos[f]
            out[self.joint_path(k)] = (M, (1.0, 1.0, 1.0))
        return out

    def frame_path(self, f: int) -> str:
        # the index keeps two names that sanitise alike ("a/b", "a_b") apart
        return f"{_ROOT}/frames/{f}_{_safe(self.frame_names[f])}"

    def segment_path(self, k: int) -> str:
        return f"{_ROOT}/skeleton/link{k}"

    def joint_path(self, k: int) -> str:
        return f"{_ROOT}/skeleton/joint{k}"

    def visual_path(self, k: int) -> str:
        v = self.visuals[k]
        return f"{self.frame_path(v.frame)}/visual{k}"

    def extent(self, Q) -> float:
        """The largest distance from the world origin of any frame origin or
        visual (its vertices, or its box) over the configurations Q (rows),
        for placing the camera."""
        r = 0.0
        for q in np.atleast_2d(np.asarray(Q, dtype=float)):
            P = self.poses(q)
            r = max(r, float(np.max(np.linalg.norm(P[:, :3, 3], axis=1))))
            for f, pts in getattr(self, "_bounds", ()):
                if len(pts):
                    w = pts @ P[f, :3, :3].T + P[f, :3, 3]
                    r = max(r, float(np.max(np.linalg.norm(w, axis=1))))
        return max(r, self.span, 0.3)


def _visual_points(v: "_Visual") -> np.ndarray:
    """Points (in the visual's frame) that bound a visual: its vertices (up to
    a few hundred) or the corners of its box; empty if unknown."""
    s = v.spec
    try:
        if v.kind == "box":
            h = 0.5 * np.asarray(s["size"], dtype=float)
            pts = np.array([[x, y, z] for x in (-h[0], h[0]) for y in (-h[1], h[1]) for z in (-h[2], h[2])])
        elif v.kind == "sphere":
            r = float(s["radius"])
            pts = r * np.vstack([np.eye(3), -np.eye(3)])
        elif v.kind == "cylinder":
            # meshcat's cylinder: axis y (the origin already turns it to the URDF's z)
            r, h = float(s["radius"]), 0.5 * float(s["length"])
            pts = np.array([[x, y, z] for x in (-r, r) for y in (-h, h) for z in (-r, r)])
        elif v.kind == "mesh":
            pts = _mesh_points(s.get("path") or s.get("filename") or "")
            if pts is None or len(pts) == 0:
                return np.zeros((0, 3))
            if len(pts) > 400:
                pts = pts[np.linspace(0, len(pts) - 1, 400).astype(int)]
        else:
            return np.zeros((0, 3))
    except Exception:  # a bound for the camera only: never fail the scene for it
        return np.zeros((0, 3))
    return pts @ v.local[:3, :3].T + v.local[:3, 3]


def _mesh_points(path):
    """Vertices of an STL, OBJ or DAE file (DAE in metres, by its <unit>), or None."""
    if not os.path.isfile(path):
        return None
    ext = os.path.splitext(path)[1].lower()
    if ext == ".stl":
        with open(path, "rb") as f:
            data = f.read()
        if len(data) >= 84:
            n = int(np.frombuffer(data, dtype="<u4", count=1, offset=80)[0])
            if 84 + 50 * n == len(data):
                rec = np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
                return np.frombuffer(data, dtype=rec, count=n, offset=84)["v"].reshape(-1, 3).astype(float)
        text = data.decode("ascii", errors="replace")
        return np.array([[float(x) for x in ln.split()[1:4]] for ln in text.splitlines() if ln.strip().startswith("vertex")])
    if ext == ".obj":
        with open(path, "r", encoding="utf-8", errors="replace") as f:
            return np.array([[float(x) for x in ln.split()[1:4]] for ln in f if ln.startswith("v ")])
    if ext == ".dae":
        import xml.etree.ElementTree as ET

        root = ET.parse(path).getroot()
        unit = 1.0
        pts = []
        for el in root.iter():
            tag = el.tag.rsplit("}", 1)[-1]
            if tag == "unit" and el.get("meter"):
                unit = float(el.get("meter"))
            elif tag == "float_array" and "position" in (el.get("id") or "").lower() and el.text:
                a = np.array(el.text.split(), dtype=float)
                pts.append(a[: len(a) // 3 * 3].reshape(-1, 3))
        return unit * np.concatenate(pts) if pts else None
    return None


def _safe(name: str) -> str:
    return "".join(c if (c.isalnum() or c in "-_.") else "_" for c in name) or "_"


# --------------------------------------------------------------------------
# meshcat objects
# --------------------------------------------------------------------------

def _hex(rgb) -> int:
    r, g, b = (min(max(int(round(255 * float(c))), 0), 255) for c in rgb[:3])
    return (r << 16) | (g << 8) | b


def _material(rgba):
    import meshcat.geometry as mg

    rgba = tuple(rgba)
    a = float(rgba[3]) if len(rgba) > 3 else 1.0
    return mg.MeshLambertMaterial(color=_hex(rgba), opacity=a, transparent=a < 1.0)


class _MeshFileObject:
    """A mesh file drawn with its own materials: meshcat's ``_meshfile_object``
    (the viewer's Collada/OBJ loaders keep the file's colours), which
    meshcat-python 0.3 has no class for."""

    def __init__(self, data, fmt):
        import uuid

        self.uuid = str(uuid.uuid1())
        self.data = data
        self.format = fmt

    def lower(self):
        return {
            "metadata": {"version": 4.5, "type": "Object"},
            "geometries": [],
            "materials": [],
            "object": {
                "uuid": self.uuid,
                "type": "_meshfile_object",
                "format": self.format,
                "data": self.data,
                "resources": {},
                "matrix": list(np.eye(4).flatten()),
            },
        }


def _mesh_object(spec: dict, color):
    """A meshcat object for a mesh visual, or None (with a warning) if its file
    cannot be found or read."""
    import meshcat.geometry as mg

    path = spec.get("path") or spec.get("filename")
    if not path or not os.path.isfile(path):
        warnings.warn(f"opspace.viewer: mesh file not found, skipped: {spec.get('filename')!r}")
        return None
    ext = os.path.splitext(path)[1].lower()
    rgba = color if color is not None else spec.get("rgba")
    if ext == ".stl":
        geom = mg.StlMeshGeometry.from_file(path)
    elif ext == ".dae":
        if rgba is None:
            with open(path, "r", encoding="utf-8", errors="replace") as f:
                return _wrap_object(_MeshFileObject(f.read(), "dae"))
        geom = mg.DaeMeshGeometry.from_file(path)
    elif ext == ".obj":
        geom = mg.ObjMeshGeometry.from_file(path)
    else:
        warnings.warn(f"opspace.viewer: mesh format {ext!r} not supported (STL, DAE, OBJ), skipped: {path}")
        return None
    return mg.Mesh(geom, _material(rgba if rgba is not None else DEFAULT_VISUAL_COLOR))


def _wrap_object(raw: "_MeshFileObject"):
    import meshcat.geometry as mg

    class _Obj(mg.Object):
        def __init__(self):  # noqa: D401 - thin adapter
            self.uuid = raw.uuid

        def lower(self):
            return raw.lower()

    return _Obj()


def _visual_object(v: _Visual, color):
    import meshcat.geometry as mg

    s = v.spec
    rgba = color if color is not None else s.get("rgba")
    if v.kind == "mesh":
        return _mesh_object(s, color)
    mat = _material(rgba if rgba is not None else DEFAULT_VISUAL_COLOR)
    if v.kind == "box":
        return mg.Mesh(mg.Box([float(x) for x in s["size"]]), mat)
    if v.kind == "sphere":
        return mg.Mesh(mg.Sphere(float(s["radius"])), mat)
    if v.kind == "cylinder":
        return mg.Mesh(mg.Cylinder(float(s["length"]), float(s["radius"])), mat)
    return None


# --------------------------------------------------------------------------
# Offline recording window
# --------------------------------------------------------------------------

class _RecordingWindow:
    """Stands in for meshcat's ``ViewerWindow`` (the zmq link to the server):
    keeps the scene as the server would and builds the same static HTML, in
    process. Floats are packed in single precision, which is what the
    browser's WebGL uses anyway, to keep the file small."""

    web_url = None

    def __init__(self):
        self.commands: list[tuple[str, str, bytes]] = []  # (type, path, packed)

    def send(self, command):
        import umsgpack

        data = command.lower()
        packed = umsgpack.packb(data, force_float_precision="single")
        typ, path = data["type"], data["path"]
        if typ in ("set_transform", "set_object", "set_animation"):
            # the later command of the same kind on the same node wins, as in the server's tree
            self.commands = [c for c in self.commands if not (c[0] == typ and c[1] == path)]
        elif typ == "delete":
            # applied to the recording itself: a fresh page has nothing to delete
            self.commands = [c for c in self.commands if not (c[1] == path or c[1].startswith(path + "/"))]
            return
        self.commands.append((typ, path, packed))

    def get_scene(self) -> str:
        from meshcat.servers.zmqserver import VIEWER_ROOT, create_command

        with open(os.path.join(VIEWER_ROOT, "main.min.js"), "r", encoding="utf-8") as f:
            js = f.read()
        # objects first, then properties and transforms, then the animation
        # (its tracks bind to the nodes that exist when it is loaded)
        order = {"set_object": 0, "set_property": 1, "set_transform": 1, "set_animation": 2}
        cmds = sorted(self.commands, key=lambda c: order.get(c[0], 1))
        commands = "".join(create_command(c[2]) for c in cmds)
        return _HTML_TEMPLATE.format(mainminjs=js, commands=commands)

    def decoded(self):
        """The recorded commands, decoded (for tests and tools)."""
        import umsgpack

        return [umsgpack.unpackb(c[2]) for c in self.commands]


_HTML_TEMPLATE = """<!DOCTYPE html>
<html>
<head><meta charset="utf-8"><title>opspace viewer</title>
<style>body {{margin: 0;}} #meshcat-pane {{width: 100vw; height: 100vh; overflow: hidden;}}</style>
</head>
<body>
<div id="meshcat-pane"></div>
<script>
{mainminjs}
</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
{commands}
</script>
</body>
</html>
"""


# --------------------------------------------------------------------------
# The viewer
# --------------------------------------------------------------------------

class Viewer:
    """A robot in a meshcat scene.

    ``Viewer(robot)`` records offline (for ``static_html``/``save_html``);
    ``Viewer(robot, live=True)`` starts a meshcat server (``url``) that a
    browser can watch; ``Viewer(robot, vis=meshcat.Visualizer(...))`` draws
    into an existing visualizer.
    """

    def __init__(self, robot, *, live: bool = False, vis=None, style: str = "auto", color=None, zmq_url=None):
        meshcat = _require_meshcat()
        self.scene = RobotScene(robot, style=style, color=color)
        self.robot = robot
        if vis is None:
            if live:
                vis = meshcat.Visualizer(zmq_url=zmq_url)
            else:
                vis = meshcat.Visualizer(window=_RecordingWindow())
        self.vis = vis
        self._camera_set = False
        self.camera_position = None  # world position of the camera, once placed (it looks at the origin)
        self._load()

    # -- scene -------------------------------------------------------------
    def _load(self):
        import meshcat.geometry as mg

        sc, vis = self.scene, self.vis
        vis[_ROOT].delete()
        override = sc.color
        for k, v in enumerate(sc.visuals):
            obj = _visual_object(v, override)
            if obj is None:
                continue
            node = vis[sc.visual_path(k)]
            node.set_object(obj)
            node.set_transform(v.local)
        if sc.segments:
            mat = _material(override if override is not None else ROBOT_COLOR)
            for k in range(len(sc.segments)):
                vis[sc.segment_path(k)].set_object(mg.Mesh(mg.Cylinder(1.0, sc.radius), mat))
            jmat = _material(override if override is not None else JOINT_COLOR)
            for k in range(len(sc.joints)):
                vis[sc.joint_path(k)].set_object(mg.Mesh(mg.Sphere(1.6 * sc.radius), jmat))
        elif sc.joints:
            mat = _material(override if override is not None else ROBOT_COLOR)
            for k in range(len(sc.joints)):
                vis[sc.joint_path(k)].set_object(mg.Mesh(mg.Sphere(max(1.6 * sc.radius, 0.05)), mat))

    def show_path(self, points, name: str = "desired_path", color=(1.0, 0.55, 0.0)):
        """Draws the polyline through ``points`` (K, 3), world coordinates (a
        desired path, for instance), at ``opspace/overlay/NAME``."""
        import meshcat.geometry as mg

        P = np.asarray(points, dtype=float).reshape(-1, 3)
        geom = mg.PointsGeometry(P.T)
        self.vis[f"{_ROOT}/overlay/{_safe(name)}"].set_object(mg.Line(geom, mg.LineBasicMaterial(color=_hex(color), linewidth=2)))

    def show_marker(self, point, name: str = "target", radius: float = 0.015, color=(0.9, 0.1, 0.1)):
        """Draws a sphere at ``point`` (3,), world coordinates (a goal, for
        instance), at ``opspace/overlay/NAME``."""
        import meshcat.geometry as mg

        node = self.vis[f"{_ROOT}/overlay/{_safe(name)}"]
        node.set_object(mg.Mesh(mg.Sphere(radius), _material(tuple(color) + (1.0,))))
        M = np.eye(4)
        M[:3, 3] = np.asarray(point, dtype=float).reshape(3)
        node.set_transform(M)

    def set_camera(self, Q=None, direction=(1.0, 0.75, 0.6)):
        """Place the camera to see the robot over the configurations Q (rows),
        looking at the world origin from ``direction`` (world axes)."""
        if Q is None:
            Q = [self.robot.neutral()]
        r = self.scene.extent(Q)
        d = np.asarray(direction, dtype=float)
        d = d / np.linalg.norm(d)
        w = 1.8 * r * d
        # meshcat's camera sits in a frame turned a quarter turn about x (y up):
        # its (x, y, z) is the world's (x, -z, y)
        self.vis["/Cameras/default/rotated/<object>"].set_property("position", [float(w[0]), float(w[2]), float(-w[1])])
        self.camera_position = w
        self._camera_set = True

    def display(self, q):
        """Draw the robot at configuration q."""
        q = np.asarray(q, dtype=float)
        if not self._camera_set:
            self.set_camera([q])
        for path, (M, s) in self.scene.placements(q).items():
            self.vis[path].set_transform(M @ np.diag([s[0], s[1], s[2], 1.0]))

    def play(self, t, Q, *, fps: float = 30.0, repetitions: int = 1, play: bool = True, each_frame=None):
        """Animate the configurations Q (rows) at the times t, sampled at
        ``fps`` frames per second of simulated time (nearest sample).
        ``each_frame(frame, i)``, if given, adds to each animation frame what
        else moves (``frame[path].set_transform(...)``), i the sample shown."""
        import meshcat.animation as ma

        t = np.asarray(t, dtype=float).reshape(-1)
        Q = np.atleast_2d(np.asarray(Q, dtype=float))
        if len(t) != len(Q):
            raise ValueError(f"t has {len(t)} samples but Q has {len(Q)} rows")
        if len(t) == 0:
            raise ValueError("an animation needs at least one sample")
        if not np.all(np.isfinite(t)) or not np.all(np.isfinite(Q)):
            raise ValueError("t and Q must be finite")
        if np.any(np.diff(t) < 0):
            raise ValueError("t must be non-decreasing")
        if fps <= 0:
            raise ValueError("fps must be positive")
        idx = self.frame_samples(t, fps)
        if not self._camera_set:
            self.set_camera(Q[idx])
        self.display(Q[idx[0]])
        anim = ma.Animation(default_framerate=fps)
        for k, i in enumerate(idx):
            with anim.at_frame(self.vis, k) as frame:
                for path, (M, s) in self.scene.placements(Q[i]).items():
                    node = frame[path]
                    node.set_transform(M)
                    if s != (1.0, 1.0, 1.0):
                        node.set_property("scale", "vector3", [float(x) for x in s])
                if each_frame is not None:
                    each_frame(frame, i)
        self.vis.set_animation(anim, play=play, repetitions=repetitions)
        return idx

    @staticmethod
    def frame_samples(t, fps):
        """Indices of the samples of t shown at each animation frame: the
        sample nearest to t0 + k/fps, k = 0 .. (t_end - t0)·fps."""
        t = np.asarray(t, dtype=float)
        n = int(math.floor((t[-1] - t[0]) * fps + 1e-9)) + 1
        want = t[0] + np.arange(n) / fps
        j = np.clip(np.searchsorted(t, want), 1, max(len(t) - 1, 1))
        if len(t) == 1:
            return np.zeros(n, dtype=int)
        left = t[j - 1]
        right = t[j]
        return np.where(np.abs(want - left) <= np.abs(right - want), j - 1, j)

    # -- output ------------------------------------------------------------
    def static_html(self) -> str:
        """The scene as one self-contained HTML page (meshcat's static_html)."""
        return self.vis.static_html()

    def save_html(self, path) -> str:
        html = self.static_html()
        d = os.path.dirname(os.path.abspath(path))
        os.makedirs(d, exist_ok=True)
        with open(path, "w", encoding="utf-8") as f:
            f.write(html)
        return os.fspath(path)

    @property
    def url(self):
        return self.vis.window.web_url

    def open(self):
        """Open the live viewer in a browser."""
        self.vis.open()
        return self

    def close(self):
        """Stop the meshcat server this viewer started, if any."""
        proc = getattr(self.vis.window, "server_proc", None)
        if proc is not None and proc.poll() is None:
            proc.terminate()
            try:
                proc.wait(timeout=5)
            except Exception:  # pragma: no cover
                proc.kill()


def show(robot, q=None, *, open: bool = True, style: str = "auto", color=None, zmq_url=None) -> Viewer:
    """Show the robot at q (default: neutral) in a live meshcat viewer.

    Starts a meshcat server (or connects to ``zmq_url``), prints the URL to
    open, opens it in a browser unless ``open=False``, and returns the
    :class:`Viewer` (call ``display(q)`` to move the robot, ``close()`` to
    stop the server)."""
    v = Viewer(robot, live=True, style=style, color=color, zmq_url=zmq_url)
    v.display(robot.neutral() if q is None else q)
    if open:
        v.open()
    return v


def animate(robot, t, Q, out_html=None, *, fps: float = 30.0, repetitions: float = 1, style: str = "auto", color=None,
            path=None, target=None):
    """Animate configurations Q (rows) at times t; ``repetitions`` may be
    ``math.inf`` (loop). ``path`` (K, 3) is drawn as a line (e.g. the desired
    path) and ``target`` (3,) as a sphere, both in world coordinates.

    With ``out_html``, writes a self-contained HTML file (viewer and
    animation, opens offline in any browser) and returns its path; without,
    plays it in a live viewer and returns the :class:`Viewer`."""
    v = Viewer(robot, live=out_html is None, style=style, color=color)
    if path is not None:
        v.show_path(path)
    if target is not None:
        v.show_marker(target)
    v.play(t, Q, fps=fps, repetitions=repetitions)
    return v if out_html is None else v.save_html(out_html)


def snapshot(robot, q, out_html, *, style: str = "auto", color=None) -> str:
    """Write the robot at q as a self-contained HTML file; returns its path."""
    v = Viewer(robot, style=style, color=color)
    v.display(q)
    return v.save_html(out_html)
