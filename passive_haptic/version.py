"""The package's version, a leaf module (the output layer's provenance reads it without
importing the package's public facade)."""

__version__ = "0.1.0"
