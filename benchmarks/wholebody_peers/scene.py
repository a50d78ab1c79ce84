"""The shared Talos task and MuJoCo plant: ``python/opspace/wholebody/scene.py`` (numpy +
mujoco only), loaded here by its path so that the peers' virtual environments, which do
not install opspace, run the same file as opspace's own demo and tests."""
import importlib.util
import os
import sys

_PATH = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "python", "opspace", "wholebody", "scene.py")
_spec = importlib.util.spec_from_file_location("_opspace_wholebody_scene", _PATH)
_mod = importlib.util.module_from_spec(_spec)
sys.modules[_spec.name] = _mod
_spec.loader.exec_module(_mod)
globals().update({k: v for k, v in vars(_mod).items() if not k.startswith("__")})
