"""Pictures drawn from result data only (matplotlib, loaded by each function when it draws).

``ball`` (the bouncing ball), ``trajectory`` (a simulated palm–object trajectory), ``mode_graph``
(the mode graph), ``tree`` (a single-mode planning tree and path), ``hybrid_plan`` (a multi-mode
plan: paths by mode, jumps marked), ``histogram`` (the RRT vs RG-RRT experiment).
"""
