"""camlight's version, in a module of its own so that the modules inside the package (the disk
cache's keys) read it without importing the package's face (`camlight/__init__.py`, which names
the pipeline's modules)."""

__version__ = "0.1.0"
