"""Planning, by level.

``search/``
    Generic tree search, shaped like OMPL's: the state space (bounds, metric, sampler), goals,
    the planning problem, the termination condition, the strategies and the one compiled tree
    loop. It knows nothing of palms, except that a switching-surface goal reads the model's
    compiled guards.
``palm/``
    The palm's propagators (the dynamics of one contact mode) and their compiled kernels, the
    palm's limits and contact margins, RRT and RG-RRT on them, the single-mode record, and the
    adapter to OMPL's control planners.
``hybrid/``
    The two-level hybrid planner: mode sequences over the mode graph, the transitions between
    modes, the planner and its record.
``tasks/``
    Task files: single-mode and multi-mode, validated with pydantic.

At this level: :mod:`.plan` (the one :class:`~nonprehensile.planning.plan.Plan` type),
:mod:`.plan_file` (plan files), :mod:`.registry` (the planners, by name), :mod:`.replay`
(open-loop replay in the forward simulator) and :mod:`.margins` (a plan's contact margins).
"""
