"""Where a study's jobs run: in this process, in worker processes, or as Ray tasks.

Every backend hands its jobs to one driver loop (:func:`drive`): submit the ready jobs, wait
for any to end, pass its result on (which may unblock a chain's next stage, submitted at once)
or its traceback, and drain the training-progress queue in between. Workers and Ray tasks run
``agents.study.worker.execute_job`` with one torch thread each.
"""

from __future__ import annotations

import os
import socket
import sys
import traceback
from typing import Any, Callable, Iterable

from agents.errors import AgentError
from agents.runs import interrupts
from agents.study.lifeline import worker_init
from agents.study.worker import execute_job, remove_scratch
from infra.names import printable
from infra.paths import CODE_ROOT as ROOT  # the folder holding the packages, for the workers' imports

ResultFn = Callable[[dict[str, Any]], list[dict[str, Any]]]
"""Called with each finished job's result; returns the payloads of the jobs it unblocks."""
ErrorFn = Callable[[int, str], None]
ProgressSink = Callable[[int, dict[str, int]], None]
"""``progress(job, {run name: training episodes done})``."""
#: seconds the driver waits for a job before it drains the progress queue again
POLL_SECONDS = 0.5
#: a worker's exit code when the driver's SIGTERM stopped its job (128 + 15, as the shell says)
EXIT_SIGTERM = 143


def drive(
    payloads: list[dict[str, Any]],
    submit: Callable[[dict[str, Any]], Any],
    wait: Callable[[list[Any]], tuple[Iterable[Any], list[Any]]],
    result_of: Callable[[Any], dict[str, Any]],
    on_result: ResultFn,
    on_error: ErrorFn,
    between: Callable[[], None] = lambda: None,
    slots: int | None = None,
) -> None:
    """The one driver loop: ``submit(payload)`` gives a handle, ``wait(pending)`` gives (done,
    still pending), ``result_of(handle)`` the job's result or its exception; ``between`` runs
    after every wait (the progress queue) and after every result (a pending Ctrl+C).

    At most ``slots`` jobs are submitted at a time (``None``: all at once), and a free slot
    takes the costliest ready job (``payload["cost"]``; ties in the order given). A chain's next
    stage, whose cost is what is left of its chain, so goes ahead of shorter work instead of
    waiting behind every job submitted before it, as it did in a worker pool's queue."""
    jobs = {}
    pending = []
    ready = sorted(payloads, key=lambda payload: -float(payload.get("cost", 0.0)))  # stable

    def fill() -> None:
        while ready and (slots is None or len(pending) < slots):
            payload = ready.pop(0)
            handle = submit(payload)
            jobs[handle] = payload["job"]
            pending.append(handle)

    fill()
    while pending:
        done, pending = wait(pending)
        pending = list(pending)
        between()
        for handle in done:
            try:
                result = result_of(handle)
            except Exception:  # a bug in one job must not cost the rest of the study
                on_error(jobs[handle], failure_text())
                continue
            ready.extend(on_result(result) or [])  # a chain's next stage
            ready.sort(key=lambda payload: -float(payload.get("cost", 0.0)))
            between()
        fill()


class _CallQueue:
    """A ``put`` that calls the driver's progress sink directly (jobs run in this process)."""

    def __init__(self, sink: ProgressSink):
        self.sink = sink

    def put(self, item: tuple[int, dict[str, int]]) -> None:
        """Hand one progress report to the sink."""
        self.sink(*item)


def _drain(queue: Any, sink: ProgressSink | None) -> None:
    if queue is None or sink is None:
        return
    import queue as queue_module

    while True:
        try:
            item = queue.get_nowait()
        except (queue_module.Empty, EOFError, OSError, BrokenPipeError):
            return
        except Exception:  # ray.util.queue.Empty and friends
            return
        sink(*item)


def failure_text() -> str:
    """What a failed job reports, for the exception being handled: a bug's traceback, but an
    ``OSError`` (a full disk or temp folder, a file-size limit, a read-only folder) in one line
    naming the file, as every command reports it; it was a page of PIL's traceback."""
    exc = sys.exc_info()[1]
    if isinstance(exc, AgentError):  # the project's one-line refusals (a job folder in use)
        return printable(str(exc))
    if isinstance(exc, OSError) and exc.strerror:
        return printable(f"{exc.filename}: {exc.strerror}" if exc.filename else exc.strerror)
    return traceback.format_exc()


class WorkerDied(interrupts.Interrupted):
    """A worker process ended without a result (SIGKILL, out of memory): the pool is broken
    and its other workers were stopped, their jobs' checkpoints kept. The study stops as if
    interrupted (one line, exit 130: stopped, resumable), not with a failed job's traceback
    for every job the pool had."""


def ignore_sigint() -> None:
    """Worker and manager processes ignore Ctrl+C: the terminal sends it to the whole process
    group, and the driver alone decides (it stops the workers and says so in one line)."""
    worker_init(None)


def execute_pool_job(payload: dict[str, Any], progress_queue: Any = None) -> dict[str, Any]:
    """:func:`execute_job` in a pool worker, which ends its process when a signal stopped the
    job. The driver stops its workers with SIGTERM; a training takes that as a request (it
    finishes the step and keeps its checkpoint) and raises ``Interrupted``, which the pool
    would send back as a failed job before taking the next one from its queue. A worker so
    kept alive waited for ever on the queue's lock, held by a sibling that was terminated
    inside ``get``, and the driver's exit, which joins every worker, hung with it."""
    try:
        return execute_job(payload, progress_queue)
    except interrupts.Interrupted:
        os._exit(EXIT_SIGTERM)


def stop_workers(processes: list[Any], grace_seconds: float = 5.0) -> None:
    """SIGTERM to each of our worker processes, then SIGKILL to any still alive after
    ``grace_seconds``: one left running keeps the interpreter from exiting."""
    for process in processes:
        process.terminate()
    for process in processes:
        process.join(timeout=grace_seconds)
    for process in processes:
        if process.is_alive():
            process.kill()
            process.join(timeout=grace_seconds)


def default_workers() -> int:
    """All cores."""
    return max(1, os.cpu_count() or 1)


class _Inline:
    """A job to run in this process when the driver asks for its result."""

    def __init__(self, payload: dict[str, Any]):
        self.payload = payload


def _run_inline(payloads: list[dict[str, Any]], on_result: ResultFn, on_error: ErrorFn, on_progress) -> None:
    """One worker: the jobs one after the other in this process, in order."""
    interrupts.forget_signals()
    queue = _CallQueue(on_progress) if on_progress else None

    def result_of(handle: _Inline) -> dict[str, Any]:
        try:
            return execute_job(handle.payload, queue)
        except Exception:
            interrupts.raise_if_signalled()  # a Ctrl+C some library wrapped is not a failed job
            raise

    # a finished job is kept even when a Ctrl+C came at its very end: `between` runs after it
    drive(
        payloads,
        _Inline,
        lambda pending: (pending[:1], pending[1:]),
        result_of,
        on_result,
        on_error,
        interrupts.raise_if_signalled,
        slots=1,
    )


class _DaemonContext:
    """A multiprocessing context whose processes are daemonic: the progress manager's server
    serves for ever, and the interpreter's exit joins every live non-daemonic child, so one
    left behind (a manager whose start was interrupted) kept the driver alive for good."""

    def __init__(self, context: Any):
        self._context = context

    def Process(self, *args: Any, **kwargs: Any) -> Any:  # noqa: N802 (multiprocessing's name)
        """A daemonic process of the wrapped context."""
        process = self._context.Process(*args, **kwargs)
        process.daemon = True
        return process

    def __getattr__(self, name: str) -> Any:
        return getattr(self._context, name)


def stop_manager(manager: Any) -> None:
    """Stop the progress manager, in whatever state an interrupt left it: ``shutdown`` exists
    only once its server answered (it was an AttributeError), and a server started but never
    heard from is stopped by its process."""
    if manager is None:
        return
    shutdown = getattr(manager, "shutdown", None)
    if shutdown is not None:
        try:
            shutdown()
        except Exception:  # a server already gone: its process is stopped below
            pass
    process = getattr(manager, "_process", None)
    if process is not None and getattr(process, "_popen", None) is not None:
        stop_workers([process], grace_seconds=2.0)


def _death_of(processes: list[Any]) -> str:
    """How the worker that broke the pool ended (``pid 123, killed by SIGKILL``): the pool
    stops the others with SIGTERM, so the one that died otherwise is the one to name."""
    import signal
    import time

    ours = (0, EXIT_SIGTERM, -signal.SIGTERM, None)
    deadline = time.monotonic() + 2.0
    # the pool's own thread may be reaping it this very moment: its exitcode reads None once then
    while (dead := next((p for p in processes if p.exitcode not in ours), None)) is None:
        if time.monotonic() >= deadline:
            return "it ended without a word"
        time.sleep(0.05)
    code = dead.exitcode
    if code > 0:
        return f"pid {dead.pid}, exit code {code}"
    try:
        return f"pid {dead.pid}, killed by {signal.Signals(-code).name}"
    except ValueError:
        return f"pid {dead.pid}, killed by signal {-code}"


def _stop_pool(pool: Any, started: dict[int, Any]) -> None:
    """Cancel what is queued, stop every worker we started (SIGTERM, then SIGKILL), let the
    pool's thread see them end, and remove their scratch folders."""
    if pool is None:
        return
    # shutdown() sets _processes to None, so take the list first (it was an AttributeError)
    processes = {**started, **(getattr(pool, "_processes", None) or {})}
    pool.shutdown(wait=False, cancel_futures=True)
    stop_workers(list(processes.values()))  # our own workers only
    # Let the pool's manager thread see its dead workers and close its wake-up pipe now:
    # closing it while the interpreter's exit hook writes to it printed "Exception ignored
    # ... OSError: Bad file descriptor" after the one interrupt line (a race in
    # concurrent.futures before Python 3.12). Bounded: a stuck thread must not hang the exit.
    manager_thread = getattr(pool, "_executor_manager_thread", None)
    if manager_thread is not None:
        manager_thread.join(timeout=5.0)
    remove_scratch(list(processes))


#: what the fork server imports once, so each worker it forks starts with torch and the
#: trainer loaded (a spawned worker spent about 2.5 s of CPU importing them)
PRELOAD = ["agents.study.backends", "agents.runs.jobs"]
#: the longest path a Unix socket may have (``sun_path`` less its closing NUL, Linux)
MAX_SOCKET_PATH = 107


def worker_context() -> Any:
    """The multiprocessing context of a study's workers: a fork server that has imported
    ``PRELOAD`` (one per driver process, started with the first pool), where the platform has
    one; else spawn. Either way a worker is a fresh interpreter's child, never a fork of the
    driver with its threads and locks."""
    import multiprocessing
    import tempfile

    # the fork server listens on a socket in the temp folder, and a socket's path has at most
    # 107 bytes: a long TMPDIR ("AF_UNIX path too long") gets spawned workers instead
    socket_path = len(os.fsencode(tempfile.gettempdir())) + len("/pymp-xxxxxxxx/listener-xxxxxxxx")
    if "forkserver" not in multiprocessing.get_all_start_methods() or socket_path > MAX_SOCKET_PATH:
        return multiprocessing.get_context("spawn")
    context = multiprocessing.get_context("forkserver")
    context.set_forkserver_preload(PRELOAD)
    return context


def run_local(
    payloads: list[dict[str, Any]],
    workers: int,
    on_result: ResultFn,
    on_error: ErrorFn,
    on_progress: ProgressSink | None = None,
) -> None:
    """Run the jobs in ``workers`` worker processes (``worker_context``; in this process when
    ``workers`` is 1).

    Interrupts: the manager and every worker start with Ctrl+C and SIGTERM deferred (a
    signal then only sets a flag, raised once the start is whole), whatever thread the
    kernel hands the signal to; so a signal finds the pool either not started or started,
    never half, and one clean-up stops whatever exists. Every helper process dies with the
    driver (``agents.study.lifeline``). A worker that dies (SIGKILL, out of memory) breaks
    the pool: the study stops with :class:`WorkerDied`."""
    if workers <= 1:
        _run_inline(payloads, on_result, on_error, on_progress)
        return
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    from concurrent.futures.process import BrokenProcessPool
    from multiprocessing.managers import SyncManager

    context = worker_context()
    driver = os.getpid()
    manager = None
    pool = None
    started: dict[int, Any] = {}  # every worker process started so far, by PID
    try:
        with interrupts.deferred(), interrupts.sigint_blocked():
            if on_progress:
                manager = SyncManager(ctx=_DaemonContext(context))
                manager.start(worker_init, (driver,))
            queue = manager.Queue() if manager else None
            # as many workers as asked: a chain's later stages arrive while the first ones run
            pool = ProcessPoolExecutor(
                max_workers=workers, mp_context=context, initializer=worker_init, initargs=(driver,)
            )

        def submit(payload: dict[str, Any]) -> Any:
            # the pool starts its workers on submit, each with Ctrl+C held back until it
            # ignores it: one importing torch printed a KeyboardInterrupt traceback
            with interrupts.deferred(), interrupts.sigint_blocked():
                try:
                    future = pool.submit(execute_pool_job, payload, queue)
                except BrokenProcessPool:  # a worker died while the driver was elsewhere
                    raise died() from None
                started.update(pool._processes or {})
            return future

        def result_of(future: Any) -> dict[str, Any]:
            try:
                return future.result()
            except BrokenProcessPool:
                raise died() from None

        def died() -> WorkerDied:
            return WorkerDied(
                f"a worker process died ({_death_of(list(started.values()))}); "
                "the study stopped and its other jobs keep their checkpoints"
            )

        drive(
            payloads,
            submit,
            lambda pending: wait(pending, timeout=POLL_SECONDS, return_when=FIRST_COMPLETED),
            result_of,
            on_result,
            on_error,
            lambda: _drain(queue, on_progress),
            slots=workers,
        )
    except BaseException:
        with interrupts.deferred():  # a second Ctrl+C must not leave a process behind
            _stop_pool(pool, started)
            stop_manager(manager)
        raise
    with interrupts.deferred():
        stop_manager(manager)
        # the workers take a few seconds to exit; let them while the driver writes the report
        # (the interpreter still joins them before it exits)
        pool.shutdown(wait=False)


def ray_runtime_env(address: str | None) -> dict[str, Any]:
    """What Ray workers need to import this project: PYTHONPATH locally, the packages shipped
    to a remote cluster (whose nodes must have the requirements installed)."""
    env_vars = {"RAY_USAGE_STATS_ENABLED": "0", "OMP_NUM_THREADS": "1"}
    if address is None:
        path = os.pathsep.join(
            [str(ROOT)] + ([os.environ["PYTHONPATH"]] if os.environ.get("PYTHONPATH") else [])
        )
        return {"env_vars": {**env_vars, "PYTHONPATH": path}}
    return {"env_vars": env_vars, "py_modules": [str(ROOT / "agents"), str(ROOT / "sim")]}


def check_ray_address(address: str, timeout: float = 5.0) -> None:
    """Fail fast with ``AgentError`` when ``host:port`` (or ``ray://host:port``) does not answer;
    ``ray.init`` would otherwise keep retrying for minutes. ``auto`` is left to Ray."""
    if address == "auto":
        return
    target = address.split("://", 1)[-1]
    host, sep, port = target.rpartition(":")
    if not sep or not port.isdigit():
        raise AgentError(
            f"--ray-address {address!r}: use HOST:PORT (the head node's GCS port, usually 6379), ray://HOST:PORT or auto"
        )
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=timeout).close()
    except OSError as exc:
        raise AgentError(
            f"cannot start Ray at {address}: nothing answers there ({exc.strerror or exc}); is the head node running (ray start --head)?"
        ) from None


def _start_ray(ray: Any, workers: int, address: str | None) -> None:
    """``ray.init`` on ``address`` or locally with ``workers`` CPUs; a refusal is one line."""
    if address:
        check_ray_address(address)
    # Ray starts its task workers at nice 15: beside any other busy process (a second study,
    # the test suite's other worker) they got 4 % of a core and a smoke study ran out of time.
    # A study's workers are the work, not a background chore; a cluster keeps its own setting.
    os.environ.setdefault("RAY_worker_niceness", "0")
    try:
        if address:
            ray.init(address=address, log_to_driver=False, runtime_env=ray_runtime_env(address))
        else:
            ray.init(
                num_cpus=workers,
                include_dashboard=False,
                log_to_driver=False,
                runtime_env=ray_runtime_env(None),
            )
    except (ConnectionError, ValueError, RuntimeError) as exc:
        where = f"at {address}" if address else "locally"
        first = str(exc).strip().splitlines()[0][:200] if str(exc).strip() else type(exc).__name__
        raise AgentError(f"cannot start Ray {where}: {first}") from None
    # ray.init replaces the SIGTERM handler (and its core worker SIGINT's): ours say what
    # was kept and how to go on
    interrupts.install_handlers()


def run_ray(
    payloads: list[dict[str, Any]],
    workers: int,
    address: str | None,
    on_result: ResultFn,
    on_error: ErrorFn,
    on_progress: ProgressSink | None = None,
) -> None:
    """Submit the jobs as Ray tasks to ``address``, or to a local Ray with ``workers`` CPUs."""
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    try:
        import ray
    except ImportError:
        raise AgentError("the ray backend needs the 'ray' package: pip install 'ray[default]'") from None
    started_here = not ray.is_initialized()
    if started_here:
        _start_ray(ray, workers, address)
    refs: list[Any] = []
    try:
        queue = None
        if on_progress is not None:
            from ray.util.queue import Queue

            queue = Queue(actor_options={"num_cpus": 0})
        task = ray.remote(num_cpus=1, max_retries=1)(execute_job)

        def submit(payload: dict[str, Any]) -> Any:
            refs.append(task.remote(payload, queue))
            return refs[-1]

        drive(
            payloads,
            submit,
            lambda pending: ray.wait(pending, num_returns=1, timeout=POLL_SECONDS),
            ray.get,
            on_result,
            on_error,
            lambda: _drain(queue, on_progress),
            slots=workers,
        )
    except BaseException:
        for ref in refs:
            try:
                ray.cancel(ref, force=True)
            except Exception:
                pass
        raise
    finally:
        if started_here:
            with interrupts.deferred():  # a second Ctrl+C must not leave Ray's processes running
                ray.shutdown()
