"""The viser web UI. The only subpackage of the project that imports viser."""
