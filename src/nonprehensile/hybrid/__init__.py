"""hybrid subpackage."""
