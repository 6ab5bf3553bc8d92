"""Sweeps on a Dask distributed cluster: the workers evaluate points, the client writes the rows.

The plan is sent once to every worker (``scatter`` with ``broadcast``) and each task names it
by its key, so a task carries one grid point and a method, not the plan; each worker keeps its
own kinematics cache (``kinematics.maximal_patterns``) across the tasks it runs, as a ``--jobs`` process
does. At most ``window`` tasks are on the cluster at once; rows come back as they complete and
:func:`robustness_cli.batch.sweep.run` writes each one at once, putting the files in grid order at the
end. The sweep waits for the first worker to join. Needs the ``dask`` extra, on the client and
on every worker, beside this package.
"""

from __future__ import annotations

import contextlib
import itertools
import uuid

from ..errors import InputError
from .grid import compute

INSTALL_HINT = "--scheduler needs Dask distributed: pip install 'robustness-cli[dask]'"


class MissingDask(InputError):
    """dask[distributed] is not installed."""

    def __init__(self):
        super().__init__(INSTALL_HINT)

    def __str__(self):
        return INSTALL_HINT


class ClusterError(RuntimeError):
    """The scheduler cannot be reached, or the cluster lost the work (reported with exit status 1)."""


def _distributed():
    try:
        import distributed
    except ImportError:
        raise MissingDask() from None
    return distributed


def connect(scheduler):
    """(client, owned): a ``distributed.Client`` as given, or a new one for an address or cluster."""
    distributed = _distributed()
    if isinstance(scheduler, distributed.Client):
        return scheduler, False
    try:
        if isinstance(scheduler, str):  # a bad address fails here, before a Client half exists
            from distributed.comm import resolve_address

            resolve_address(scheduler)
        return distributed.Client(scheduler, set_as_default=False), True
    except ValueError as exc:
        raise InputError(f"--scheduler {scheduler}: {exc}") from None
    except (OSError, TimeoutError) as exc:
        raise ClusterError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None


def _evaluate(plan, task):
    """One row, on a worker (the scattered plan arrives as the worker's own object)."""
    return _on_one_thread(compute, plan, task)


def _on_one_thread(fn, shared, item):
    """fn(shared, item) on a worker, its compiled loops on the task's own thread (the worker's
    threads share its CPUs)."""
    from ..minimum import compiled

    compiled.set_threads(1)
    return fn(shared, item)


def results(plan, tasks, scheduler, window: int | None = None):
    """Yield the rows of ``tasks`` in the order the cluster finishes them.

    ``scheduler``: a ``distributed.Client`` (used as it is), or an address or cluster (a client
    is made for it and closed at the end). ``window``: tasks on the cluster at once (default
    four per worker thread, at least 16). Closing the generator (an error or Ctrl-C in the
    caller) cancels the tasks still queued.
    """
    distributed = _distributed()
    todo = iter(tasks)
    head = list(itertools.islice(todo, 1))
    if not head:
        return
    todo = itertools.chain(head, todo)
    _ = plan.sweep_id  # computed once here, so that the workers receive it with the plan
    client, owned = connect(scheduler)
    token = uuid.uuid4().hex[:8]
    pending = set()
    try:
        try:
            client.wait_for_workers(1)  # workers may join late (batch jobs) and leave early: Dask copes
            plan_ref = client.scatter(plan, broadcast=True, hash=False)
            threads = sum(client.nthreads().values())
        except (OSError, TimeoutError) as exc:
            raise ClusterError(f"the Dask scheduler stopped answering: {exc}") from None
        window = window or max(16, 4 * threads)

        def submit(task):
            fut = client.submit(_evaluate, plan_ref, task, key=f"robustness-{plan.sweep_id}-{token}-{task.row}",
                                pure=False)
            pending.add(fut)
            return fut

        queue = distributed.as_completed([submit(t) for t in itertools.islice(todo, window)], loop=client.loop)
        for fut in queue:
            pending.discard(fut)
            rec = _collected(fut, distributed)
            nxt = next(todo, None)
            if nxt is not None:
                queue.add(submit(nxt))
            yield rec
    finally:
        _cancel(client, pending)
        if owned:
            client.close()


def _cancel(client, pending) -> None:
    """Cancel the futures still ``pending`` (the scheduler may already be gone: nothing is left to clean)."""
    if pending:
        try:
            client.cancel(list(pending))
        except Exception:
            pass


def _collected(fut, distributed):
    """The value of a finished future, released; ClusterError when the cluster lost the work."""
    try:
        value = fut.result()
    except (distributed.KilledWorker, distributed.CancelledError, OSError, TimeoutError) as exc:
        raise ClusterError(f"the Dask cluster lost the work: {type(exc).__name__}: {exc}") from None
    fut.release()
    return value


@contextlib.contextmanager
def worker_map(fn, shared, scheduler):
    """A map over the workers of a Dask cluster for the whole ``with`` block: ``shared`` is sent
    once to every worker, and ``run(items)`` yields ``(i, fn(shared, items[i]))`` in the order the
    cluster finishes them (closing it cancels the tasks still queued). ``scheduler`` as for
    :func:`results`; a client made here is closed at the end."""
    distributed = _distributed()
    client, owned = connect(scheduler)
    token = uuid.uuid4().hex[:8]
    calls = itertools.count()
    try:
        try:
            client.wait_for_workers(1)
            ref = client.scatter(shared, broadcast=True, hash=False)
        except (OSError, TimeoutError) as exc:
            raise ClusterError(f"the Dask scheduler stopped answering: {exc}") from None

        def run(items):
            call = next(calls)
            futures = {client.submit(_on_one_thread, fn, ref, item, key=f"robustness-map-{token}-{call}-{i}",
                                     pure=False): i
                       for i, item in enumerate(items)}
            pending = set(futures)
            try:
                for fut in distributed.as_completed(list(futures), loop=client.loop):
                    pending.discard(fut)
                    yield futures[fut], _collected(fut, distributed)
            finally:
                _cancel(client, pending)

        yield run
    finally:
        if owned:
            client.close()
