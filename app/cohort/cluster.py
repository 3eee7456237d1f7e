"""The Dask cluster a cohort runs on: a LocalCluster on this machine (processes — the simulation is
CPU-bound pure Python, so threads would share one GIL — one thread each, scheduler and workers bound
to 127.0.0.1, no dashboard unless asked), or an existing cluster given by its scheduler address."""

from __future__ import annotations

import logging
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

LOOPBACK = "127.0.0.1"


class ClusterError(RuntimeError):
    """The cluster could not be started or reached (exit 2)."""


@contextmanager
def cohort_client(workers: int = 0, scheduler: str = "", dashboard: str | None = None,
                  connect_timeout_s: float = 15.0) -> Iterator[Any]:
    """A `dask.distributed.Client`: on `scheduler` when given, else on a new LocalCluster of `workers`
    processes (0: one per core) on 127.0.0.1. `dashboard`: an address such as "127.0.0.1:8787"
    (None: no dashboard)."""
    import os

    from dask.distributed import Client, LocalCluster

    if scheduler:
        try:
            client = Client(scheduler, timeout=f"{connect_timeout_s}s")
        except (OSError, TimeoutError) as err:
            raise ClusterError(f"--scheduler {scheduler}: cannot reach the scheduler within "
                               f"{connect_timeout_s:g} s ({err}); start it with `dask scheduler` and check the address") from None
        try:
            yield client
        finally:
            client.close()
        return
    n = workers or (os.cpu_count() or 1)
    # without a dashboard the scheduler still serves its health/metrics routes over HTTP, by default on
    # port 8787: an ephemeral loopback port instead, so two cohorts never contend for it
    quiet = {} if dashboard else {"scheduler_kwargs": {"dashboard": False, "dashboard_address": f"{LOOPBACK}:0"}}
    try:
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, host=LOOPBACK,
                               dashboard_address=dashboard, silence_logs=logging.CRITICAL, **quiet)
    except (OSError, TimeoutError, RuntimeError, ValueError) as err:
        raise ClusterError(f"the local Dask cluster ({n} worker process(es) on {LOOPBACK}) did not start: {err}; "
                           "try fewer --workers, or a free --dashboard address") from None
    try:
        client = Client(cluster)
        try:
            yield client
        finally:
            client.close()
    finally:
        cluster.close()


def describe(client: Any) -> str:  # noqa: ANN401
    """One line: the scheduler's address and the workers' count and threads."""
    info = client.scheduler_info()
    workers = info.get("workers", {})
    threads = sum(int(w.get("nthreads", 0)) for w in workers.values())
    return f"Dask scheduler {client.scheduler.address}: {len(workers)} worker(s), {threads} thread(s)"
