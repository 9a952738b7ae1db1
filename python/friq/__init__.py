"""friq: fuzzy rule-bases learned by FRIQ-learning on top of FIVE interpolation.

Load a rule file, ask it for q and actions, train and reduce it on a built-in or a Python
(Gymnasium-API) environment, evaluate it and write its report, with the friq library's own
code: the answers are the bits `friq infer` prints, the files those the command line writes.
`sweep` runs many trainings, and `evaluate` and `reduce` judge, in process or on an executor's workers
(`friq.ray.Executor` for Ray).

>>> import friq
>>> rb = friq.load("rulebases/cartpole.frb")
>>> action, q = rb.best_action([1.0, 0.0, 0.05, -1.0])
"""

from ._friq import *  # noqa: F401,F403
from ._friq import __all__ as _native_all
from ._judging import evaluate, reduce  # noqa: F811 (`executor=` on the native ones)
from ._sweep import sweep

__all__ = [*(n for n in _native_all if not n.startswith("_")), "sweep"]
