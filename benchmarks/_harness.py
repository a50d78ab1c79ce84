"""This tree's python/opspace/bench.py (the harness of the Python rows), loaded by path: a
--baseline-python interpreter whose installed opspace is another commit's runs the same
harness on its own opspace."""

import importlib.util
import os

_PATH = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "python", "opspace", "bench.py")
_spec = importlib.util.spec_from_file_location("opspace_bench_harness", _PATH)
harness = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(harness)
opspace = harness.opspace
