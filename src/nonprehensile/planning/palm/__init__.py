"""The palm as a planning system: propagators and kernels, limits, RRT / RG-RRT, the OMPL adapter."""
