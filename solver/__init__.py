"""Compact numba weakly compressible SPH solver for 3D dam-break studies (see docs/physics.md)."""
__version__ = "0.1.0"

# before anything is compiled: Numba reads its target at the first compilation
from . import vector_width  # noqa: E402,F401
