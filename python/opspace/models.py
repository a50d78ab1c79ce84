"""Built-in robot models.

>>> import opspace
>>> sorted(opspace.models.names())[:2]
['planar_2r', 'rp_arm']
"""

from . import _core


def names():
    """Names of the built-in models."""
    return list(_core.builtin_names())


def load(name):
    """Load a built-in model by name (see :func:`names`)."""
    from . import Robot

    return _core.load_builtin(Robot, name)
