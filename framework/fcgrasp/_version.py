"""The version of fcgrasp (the one in pyproject.toml), at the bottom so every layer may name it."""

__version__ = "0.1.0"
