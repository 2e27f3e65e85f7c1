"""Generic tree search: state space, goals, problem, termination, strategies and the compiled loop."""
