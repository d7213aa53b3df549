"""freepiston: dynamics of free-piston Stirling engines.

Describe an engine (a TOML file, :func:`load_engine`), then solve it in the time
domain (:mod:`freepiston.nodal`) or by equivalent linearization
(:mod:`freepiston.linearized`).
"""

from .engine import Engine, bundled_engines, load_engine
from .errors import EngineInputError, FreepistonError, SolverError

__all__ = [
    "Engine",
    "EngineInputError",
    "FreepistonError",
    "SolverError",
    "bundled_engines",
    "load_engine",
]
__version__ = "0.1.0"
