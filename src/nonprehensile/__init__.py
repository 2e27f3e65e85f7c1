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

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("nonprehensile")
except PackageNotFoundError:  # running from a source tree that was not installed
    __version__ = "0.0.0+unknown"

__all__ = ["__version__"]
