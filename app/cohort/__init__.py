"""A virtual cohort: one protocol set run for many simulated participants on Dask, then analysed as a
group (paired tests, effect sizes, power). `teleop cohort` and `teleop cohort-analyze`
(docs/cohort.md).

A Dask worker imports this package first when it unpickles a cohort task, before the task's module
pulls in the hot path: so the choice of build (compiled when it matches the sources) is made here.
"""

from app.compiled import use_fresh_build

use_fresh_build(warn=False)
