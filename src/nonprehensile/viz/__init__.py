"""Pictures drawn from result data only (matplotlib, loaded by each function when it draws).

``ball`` (the bouncing ball), ``trajectory`` (a simulated palm–object trajectory), ``mode_graph``
(the mode graph, thesis figure 6.1), ``tree`` (a single-mode planning tree and path with the goal
box and workspace, figure 8.3), ``hybrid_plan`` (a multi-mode plan: paths by mode, jumps marked),
``histogram`` (the RRT vs RG-RRT experiment, figure 8.2), ``time_plots`` (a plan's or an
execution's states, palm inputs and contact forces against the cone limits), ``animation`` (a
plan or execution as GIF / MP4 with the friction-cone bounds and contact forces, figure 8.4) and
``report`` (one self-contained HTML page of a plan, an execution or a study); ``data`` reads what
they draw from result objects and files.
"""
