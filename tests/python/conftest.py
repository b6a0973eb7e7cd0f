"""pytest settings of the package's suite: hypothesis examples drawn the same way on every run
(a CI gate must not pass or fail by luck), no example database written into the source tree, and
no per-example deadline (coverage slows a run, and the machine is shared)."""

from hypothesis import settings

settings.register_profile("granshear", derandomize=True, database=None, deadline=None)
settings.load_profile("granshear")
