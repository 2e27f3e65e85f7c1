"""The two-level hybrid planner (thesis chapter 7): sequences, transitions, the planner, its record."""
