"""chemoswim: articulated microrobots in Stokes flow that learn chemotaxis, from Python.

The engine is the chemoswim Rust crate (compiled into ``chemoswim._native``); this package adds

* ``chemoswim.gym``: Gymnasium environments ``chemoswim/Swim-v0`` and ``chemoswim/Chemotaxis-v0``
  (registered on import) and a vector environment stepping many swimmers in parallel in Rust;
* ``chemoswim.policy``: chemoswim policy files as NumPy (and PyTorch) networks, and back;
* ``chemoswim.ray``: the chemotaxis trials of ``chemoswim eval high`` as Ray tasks.

See docs/python.md.
"""

from ._native import __version__
from .policy import NumpyPolicy, export_policy, load_policy, shipped_policy

__all__ = ["__version__", "NumpyPolicy", "export_policy", "load_policy", "shipped_policy"]
