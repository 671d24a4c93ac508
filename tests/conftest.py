import matplotlib

matplotlib.use("Agg")  # the test process only; nbval kernels keep the inline backend

# Property tests draw the same examples on every machine and in every run (issue "same numbers
# on every machine"): no random seed per run, no example database carried between runs.
from hypothesis import settings  # noqa: E402

settings.register_profile("cbfkit", derandomize=True, database=None)
settings.load_profile("cbfkit")
