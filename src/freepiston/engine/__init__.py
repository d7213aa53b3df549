"""The engine description: file format, validation, SI model and derived quantities."""

from .loading import bundled_engines, load_engine, parse_overrides, read_engine_file
from .model import Engine
from .writing import engine_to_raw, engine_to_toml

__all__ = [
    "Engine",
    "bundled_engines",
    "engine_to_raw",
    "engine_to_toml",
    "load_engine",
    "parse_overrides",
    "read_engine_file",
]
