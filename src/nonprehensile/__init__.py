"""nonprehensile: hybrid dynamic nonprehensile manipulation with a 3-dof palm.

Subpackages
-----------
hybrid
    Generic hybrid-system core: flow sets, flow maps, jump sets (signed guards), jump maps,
    and a simulator on the hybrid time domain.
model
    The palm–object system: parameters, geometry, contact dynamics of the ten contact
    combinations, guards, impact maps, the mode graph and a forward simulator.
planning
    Contact-mode planners (RRT, RG-RRT), tasks and plan results.
"""

__all__ = ["__version__"]


def __getattr__(name: str) -> str:
    # ``__version__`` is looked up on first use: importlib.metadata costs ~0.1 s at start-up,
    # which every command would pay for a string only ``--version`` prints.
    if name != "__version__":
        raise AttributeError(f"module 'nonprehensile' has no attribute {name!r}")
    from importlib.metadata import PackageNotFoundError, version

    try:
        value = version("nonprehensile")
    except PackageNotFoundError:  # running from a source tree that was not installed
        value = "0.0.0+unknown"
    globals()["__version__"] = value
    return value
