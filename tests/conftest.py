import matplotlib

matplotlib.use("Agg")

from hypothesis import settings

# Property tests draw their examples deterministically: the same examples on every run and
# in CI (the project's rule that every random choice takes a seed).
settings.register_profile("deterministic", derandomize=True, deadline=None, print_blob=True)
settings.load_profile("deterministic")
