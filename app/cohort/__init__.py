"""A virtual cohort: one protocol set run for many simulated participants on Dask, then analysed as a
group (paired tests, effect sizes, power). `teleop cohort` and `teleop cohort-analyze`
(docs/cohort.md)."""
