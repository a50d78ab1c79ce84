"""opspace: robot kinematics, dynamics and operational-space control.

>>> import opspace
>>> robot = opspace.models.load("planar_2r")
>>> q = robot.neutral()
>>> robot.jacobian(q, "ee").shape
(6, 2)
"""

from ._errors import *  # noqa: F401,F403
from ._errors import __all__ as _errors_all
from . import _core
from ._core import __version__
import os as _os

from ._source import MjcfSource as _MjcfSource
from ._source import UrdfSource as _UrdfSource


class Robot(_core.Robot):
    """A robot model with its workspace.

    Build one with :meth:`Robot.from_urdf`, :meth:`Robot.from_urdf_string`,
    :meth:`Robot.from_dh` or :func:`opspace.models.load`. Every method that takes
    ``q`` also takes a batch ``q`` of shape ``(N, nq)`` and returns its results
    stacked on a leading axis, computed in parallel with the GIL released.
    """

    # where the robot came from (opspace.mujoco.UrdfSource for a URDF robot), for MuJoCo's compiler
    __slots__ = ("_source",)

    @classmethod
    def from_urdf(cls, path, floating_base=False, package_dirs=None, balance_inertia=False):
        """Loads a URDF file (``package_dirs``: folders for ``package://`` meshes)."""
        robot = super().from_urdf(path, floating_base=floating_base, package_dirs=package_dirs, balance_inertia=balance_inertia)
        with open(path, encoding="utf-8") as f:
            xml = f.read()
        robot._source = _UrdfSource(xml, _os.path.dirname(_os.path.realpath(path)), _dirs(package_dirs), floating_base, _os.fspath(path))
        return robot

    @classmethod
    def from_urdf_string(cls, xml, floating_base=False, package_dirs=None, base_dir=None, balance_inertia=False):
        """Loads a URDF document from a string; ``base_dir`` resolves relative mesh names."""
        robot = super().from_urdf_string(xml, floating_base=floating_base, package_dirs=package_dirs, base_dir=base_dir,
                                         balance_inertia=balance_inertia)
        robot._source = _UrdfSource(xml, None if base_dir is None else _os.fspath(base_dir), _dirs(package_dirs), floating_base)
        return robot


    def __reduce__(self):
        # pickled as its constructor call (see the Rust docs of the bindings' pickle.rs), and
        # where it came from (for MuJoCo)
        rebuild, args = super().__reduce__()
        source = getattr(self, "_source", None)
        return (rebuild, args) if source is None else (rebuild, args, (None, {"_source": source}))

    @classmethod
    def from_mjcf(cls, path, constraints="refuse"):
        """Loads an MJCF file compiled by MuJoCo's own compiler (defaults,
        includes, inertias from geoms resolved by MuJoCo; see
        :mod:`opspace.mjcf`). ``constraints="ignore"`` loads the rigid-body tree
        of a model with equality constraints or tendons with stiffness, damping
        or limits (refused by default, naming the element)."""
        from . import mjcf

        return mjcf.robot(cls, mjcf.compile_file(path), constraints, _MjcfSource(path=_os.fspath(path)), f"MJCF {_os.fspath(path)}")

    @classmethod
    def from_mjcf_string(cls, xml, constraints="refuse", assets=None):
        """Loads an MJCF document (``assets``: {file name: bytes} for meshes it names)."""
        from . import mjcf

        return mjcf.robot(cls, mjcf.compile_string(xml, assets), constraints, _MjcfSource(xml=xml), "MJCF document")


def _dirs(package_dirs):
    return tuple(_os.fspath(d) for d in (package_dirs or ()))


from . import models  # noqa: E402
from . import control, sim, trajectory  # noqa: E402
from . import linalg, representations  # noqa: E402
from ._core import IkResult  # noqa: E402

#: Submodules imported on first use (``opspace.viewer.show(...)`` works after
#: ``import opspace``): they pull in matplotlib, meshcat or argparse.
_LAZY = ("viewer", "plots", "interop", "cli", "bench")


def __getattr__(name):
    if name in _LAZY:
        import importlib

        return importlib.import_module(f".{name}", __name__)  # binds the attribute on the package too
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_LAZY))


__all__ = ["Robot", "models", "control", "sim", "trajectory", "linalg", "representations", "IkResult", "__version__"] + list(_LAZY) + list(
    _errors_all
)
