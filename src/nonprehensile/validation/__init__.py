"""validation subpackage."""
