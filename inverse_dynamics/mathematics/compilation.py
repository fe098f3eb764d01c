# Copyright 2026 The inverse_dynamics Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
The numba kernels' registry: each compiles once, with argument types given up front, visibly.

Every module with ``@njit(cache=True)`` kernels registers them (:func:`register_kernels`) under
a *use* (``'joint states'``, the node's hot path; ``'one state'``, compute_torques; ...) with
the argument types of their one compiled version. A kernel compiles on its first call, or up
front when a program asks for the uses it needs (:func:`compile_kernels`), and then takes no
other types: numba converts a writable array into a read-only parameter, so read-only and
writable inputs share the code, and a type that does not convert is a ``TypeError`` rather than
a second compile in the middle of a control loop. Compiled code is kept in numba's disk cache
(``__pycache__`` next to the module, or ``NUMBA_CACHE_DIR``) and loads in milliseconds after the
first time. Every compile that runs says so, with progress, through the function given to
:func:`report_compiles` (the node's log, a tool's stderr).

:func:`compile_kernels` can spread the kernels over worker processes (one core each), and
:func:`compile_in_background` lets one worker compile kernels a program needs later while the
program goes on. ``inverse_dynamics_node --precompile`` compiles every kernel of the package.
Imports numpy and numba only (the kernels' modules when asked to import them).
"""

import array
import atexit
import importlib
import os
import selectors
import subprocess
import sys
import threading
import time

from numba import typeof, types
from numba.core.caching import NullCache
from numba.core.registry import CPUDispatcher

COMPILING_MESSAGE = 'compiling numba kernels (first run only: cached on disk afterwards)'
HEARTBEAT = 5.0  # [s] a compile that takes longer than this says so again
# Every module that registers kernels, for compile_kernels() of everything (--precompile).
KERNEL_MODULES = (
    'inverse_dynamics.mathematics.dynamics',
    'inverse_dynamics.mathematics.differentiation',
    'inverse_dynamics.mathematics.observer',
    'inverse_dynamics.mathematics.regressor',
    'inverse_dynamics.offline.csv_files',
    'inverse_dynamics.offline.bags',
    'inverse_dynamics.offline.profiles',
    'inverse_dynamics.plant.arm',
)
# A worker is this package run in a process of its own: -c, not -m, so that this module is
# imported once, under its own name.
_WORKER = ('import sys; from inverse_dynamics.mathematics.compilation import compile_worker; '
           'sys.exit(compile_worker())')

# The float64 fields of rclpy messages (array.array('d')), as numba types them.
MESSAGE_BUFFER = typeof(array.array('d'))


def argument_type(ndim: int, dtype=types.float64, writable: bool = False):
    """
    Return the numba type of a C-contiguous array argument, read-only unless ``writable``.

    A read-only parameter takes writable arrays as well (numba converts them); a writable one
    takes writable arrays only, so outputs are writable and inputs read-only.

    :param ndim: the number of dimensions.
    :param dtype: the element type (a numba type).
    :param writable: whether the kernel writes into it.
    :return: a ``numba.types.Array``.
    """
    return types.Array(dtype, ndim, 'C', readonly=not writable)


class _Kernel:
    """A registered kernel: its dispatcher, argument types and use; whether it is ready."""

    def __init__(self, dispatcher, signatures, use, registrar=None):
        self.dispatcher = dispatcher
        self.signatures = signatures
        self.use = use
        self.ready = False  # compiled (or loaded) with its signatures, other types refused
        self.name = dispatcher.py_func.__name__
        # the module that registers it, which a worker imports (its kernels' module with it)
        self.registrar = registrar


_KERNELS = {}  # dispatcher -> _Kernel, in registration order
_BACKGROUND = {}  # dispatcher -> the worker process compiling it
_LOCK = threading.RLock()  # first calls may come from several threads at once
_REPORT = [None]  # the program's progress function (report_compiles)


def register_kernels(use: str, signatures) -> None:
    """
    Register kernels with the argument types of their one compiled version.

    :param use: what they serve, the name programs pass to :func:`compile_kernels`.
    :param signatures: {kernel: argument types}: ``@njit(cache=True)`` dispatchers that are
        called from Python, each with a tuple of numba types.
    :raises ValueError: if a kernel is not cached on disk or is registered twice.
    """
    registrar = sys._getframe(1).f_globals.get('__name__')
    for dispatcher, signature in signatures.items():
        if not isinstance(dispatcher, CPUDispatcher) or isinstance(dispatcher._cache, NullCache):
            raise ValueError(f'{dispatcher!r}: register numba dispatchers with cache=True')
        if dispatcher in _KERNELS:
            raise ValueError(f'{dispatcher.py_func.__name__}: registered twice')
        kernel = _KERNELS[dispatcher] = _Kernel(dispatcher, (tuple(signature),), use, registrar)
        dispatcher._compile_for_args = _first_call(kernel)


def report_compiles(progress) -> None:
    """
    Send the lines that say what compiles to ``progress`` (None: say nothing).

    :param progress: a function of one line of text, e.g. a logger's ``info``.
    """
    _REPORT[0] = progress


def uses() -> tuple:
    """Return the uses registered so far, in registration order."""
    return tuple(dict.fromkeys(kernel.use for kernel in _KERNELS.values()))


def _select(names):
    if names is None:
        return list(_KERNELS.values())
    unknown = sorted(set(names) - set(uses()))
    if unknown:
        raise ValueError(f'unknown kernel uses: {", ".join(unknown)} (registered: '
                         f'{", ".join(uses())})')
    return [kernel for kernel in _KERNELS.values() if kernel.use in names]


def _callees(kernel, seen=None):
    """Return the registered kernels that ``kernel``'s code calls (through inlined helpers)."""
    seen = set() if seen is None else seen
    found = []
    function = kernel.dispatcher.py_func
    for name in function.__code__.co_names:
        value = function.__globals__.get(name)
        if not isinstance(value, CPUDispatcher) or value in seen:
            continue
        seen.add(value)
        callee = _KERNELS.get(value)
        if callee is None:  # an inline helper or an unregistered callee: look inside
            found += _callees(_Kernel(value, (), None), seen)
        else:
            found += _callees(callee, seen) + [callee]
    return found


def _in_order(kernels):
    """Return ``kernels`` with the registered kernels they call first, each once."""
    ordered = {}
    for kernel in kernels:
        for callee in _callees(kernel) + [kernel]:
            ordered.setdefault(callee.dispatcher, callee)
    return list(ordered.values())


def _cached(kernel) -> bool:
    """Return whether numba's disk cache holds every signature of ``kernel``."""
    try:
        index = kernel.dispatcher._cache._cache_file._load_index()
        keys = {key[0] for key in index}
    except (AttributeError, OSError, TypeError, ValueError, IndexError):
        return True  # numba's cache internals moved: stay quiet rather than fail
    return all(signature in keys for signature in kernel.signatures)


def kernels_cached(names=None) -> bool:
    """
    Return whether numba's disk cache holds the kernels of these uses (None: all registered).

    :param names: uses, as registered.
    :return: false when their first calls will compile.
    """
    return all(kernel.ready or _cached(kernel) for kernel in _select(names))


def _ready(kernel) -> None:
    """Compile or load ``kernel``'s signatures (its callees' first); then refuse other types."""
    with _LOCK:
        for callee in _in_order([kernel]):
            if callee.ready:
                continue
            dispatcher = callee.dispatcher
            dispatcher._can_compile = True
            for signature in callee.signatures:
                dispatcher.compile(signature)
            dispatcher.disable_compile()
            callee.ready = True


class _Heartbeat:
    """Say every HEARTBEAT seconds that a compile is still running."""

    def __init__(self, progress):
        self._progress = progress
        self._what = None
        self._since = self._said = 0.0
        self._wake = threading.Condition()
        self._done = False
        self._thread = None
        if progress is not None:
            self._thread = threading.Thread(target=self._run, daemon=True)
            self._thread.start()

    def now(self, what):
        """Note that ``what`` starts compiling now."""
        with self._wake:
            self._what, self._since = what, time.monotonic()
            self._said = self._since

    def _run(self):
        with self._wake:
            while not self._done:
                self._wake.wait(0.5)
                now = time.monotonic()
                if self._what is not None and not self._done and now - self._said >= HEARTBEAT:
                    self._progress(f'  ... still compiling {self._what} '
                                   f'({now - self._since:.0f} s)')
                    self._said = now

    def stop(self):
        """End the thread."""
        if self._thread is not None:
            with self._wake:
                self._done = True
                self._wake.notify()
            self._thread.join()


def compile_kernels(names=None, progress=None, processes: int = 1, load: bool = True) -> int:
    """
    Compile (or load from the disk cache) the kernels of these uses, saying what compiles.

    :param names: uses, as registered (None: every kernel registered so far; import the
        modules of :data:`KERNEL_MODULES` first for all of them).
    :param progress: a function of one line of text (None: the one of :func:`report_compiles`).
    :param processes: worker processes to compile in when more than one kernel compiles
        (1: in this process).
    :param load: also load them into this process (False: only fill the disk cache).
    :return: how many kernels compiled (0: all came from the disk cache).
    """
    progress = _REPORT[0] if progress is None else progress
    kernels = _in_order(_select(names))
    missing = [kernel for kernel in kernels if not kernel.ready and not _cached(kernel)]
    started = time.monotonic()
    if missing and progress is not None:
        label = 'the whole package' if names is None else ', '.join(names)
        workers = min(processes, len(missing))
        progress(f'{COMPILING_MESSAGE}: {len(missing)} for {label}'
                 + (f', in {workers} processes' if workers > 1 else '') + ' ...')
    if len(missing) > 1 and processes > 1:
        _compile_in_workers(missing, progress, min(processes, len(missing)))
        missing_here = [kernel for kernel in missing if not _cached(kernel)]
    else:
        missing_here = missing
    if load or missing_here:
        heartbeat = _Heartbeat(progress if missing_here else None)
        try:
            for kernel in kernels if load else missing_here:
                if kernel in missing_here and progress is not None:
                    number = missing.index(kernel) + 1
                    progress(f'  {number}/{len(missing)} {kernel.name} ({kernel.use})')
                    heartbeat.now(kernel.name)
                _ready(kernel)
        finally:
            heartbeat.stop()
    if missing and progress is not None:
        progress(f'  compiled {len(missing)} kernels in {time.monotonic() - started:.1f} s')
    return len(missing)


def _worker_command():
    return [sys.executable, '-c', _WORKER]


def _compile_in_workers(kernels, progress, count):
    """Compile ``kernels`` into the disk cache in ``count`` worker processes, callees first."""
    total = len(kernels)
    pending = list(kernels)
    done = set()
    workers = []
    with selectors.DefaultSelector() as selector:
        for _ in range(count):
            try:
                worker = subprocess.Popen(_worker_command(), stdin=subprocess.PIPE,
                                          stdout=subprocess.PIPE, text=True, bufsize=1)
            except OSError:
                break
            workers.append(worker)
            selector.register(worker.stdout, selectors.EVENT_READ, worker)

        def assign(worker):
            names = {kernel.dispatcher for kernel in done}
            for kernel in pending:
                callees = {callee.dispatcher for callee in _callees(kernel)
                           if callee in kernels}
                if callees <= names:
                    pending.remove(kernel)
                    if progress is not None:
                        progress(f'  {kernels.index(kernel) + 1}/{total} {kernel.name} '
                                 f'({kernel.use}; process {workers.index(worker) + 1})')
                    worker.stdin.write(f'{kernel.registrar} {kernel.name}\n')
                    worker.stdin.flush()
                    return kernel
            return None

        busy = {}
        for worker in workers:
            busy[worker] = assign(worker)
        reported = time.monotonic()
        while any(job is not None for job in busy.values()):
            events = selector.select(timeout=HEARTBEAT)
            for key, _ in events:
                worker = key.data
                line = worker.stdout.readline()
                if not line:  # the worker died: what it had left compiles here
                    selector.unregister(worker.stdout)
                    busy[worker] = None
                    continue
                done.add(busy[worker])
                busy[worker] = assign(worker)
                reported = time.monotonic()
            for worker, job in busy.items():
                if job is None and pending and worker.poll() is None:
                    busy[worker] = assign(worker)  # its callees are done now
            running = [job.name for job in busy.values() if job is not None]
            if (progress is not None and running
                    and time.monotonic() - reported >= HEARTBEAT * 0.99):
                progress(f'  ... still compiling {", ".join(running)}')
                reported = time.monotonic()
    for worker in workers:
        try:
            worker.stdin.close()
        except OSError:
            pass
        worker.wait()


def compile_worker() -> int:
    """
    Compile the kernels named on stdin (``module name`` per line) into numba's disk cache.

    The worker of :func:`compile_kernels` and :func:`compile_in_background`: it answers each
    line with ``done module name seconds`` (or ``failed ...``) on stdout.

    :return: the exit code, 0.
    """
    for line in sys.stdin:
        module, name = line.split()
        started = time.monotonic()
        try:
            registered = {kernel.name: kernel for kernel in _KERNELS.values()
                          if kernel.registrar == module}
            if not registered:
                importlib.import_module(module)
                registered = {kernel.name: kernel for kernel in _KERNELS.values()
                              if kernel.registrar == module}
            _ready(registered[name])
        except Exception as error:  # noqa: B902 - the parent compiles it itself
            print(f'failed {module} {name} {type(error).__name__}: {error}'.replace('\n', ' '),
                  flush=True)
            continue
        print(f'done {module} {name} {time.monotonic() - started:.2f}', flush=True)
    return 0


def compile_in_background(names, progress=None):
    """
    Start one worker process that compiles the kernels of these uses into the disk cache.

    A first call of one of them in this process waits for the worker (and says so), then
    loads it from the cache. The worker ends when this process exits.

    :param names: uses, as registered.
    :param progress: a function of one line of text (None: the one of :func:`report_compiles`).
    :return: the worker process, or None when nothing needs compiling.
    """
    progress = _REPORT[0] if progress is None else progress
    missing = [kernel for kernel in _in_order(_select(names))
               if not kernel.ready and not _cached(kernel) and kernel.dispatcher
               not in _BACKGROUND]
    if not missing:
        return None
    try:
        worker = subprocess.Popen(_worker_command(), stdin=subprocess.PIPE,
                                  stdout=subprocess.DEVNULL, text=True)
        worker.stdin.write(''.join(f'{kernel.registrar} {kernel.name}\n' for kernel in missing))
        worker.stdin.close()
    except OSError:
        return None
    for kernel in missing:
        _BACKGROUND[kernel.dispatcher] = worker
    if progress is not None:
        label = ', '.join(names)
        progress(f'{COMPILING_MESSAGE}: {len(missing)} for {label} in a background process '
                 f'(pid {worker.pid}), ready for their first use')
    return worker


@atexit.register
def _stop_background():
    for worker in set(_BACKGROUND.values()):
        if worker.poll() is None:
            worker.terminate()


def _first_call(kernel):
    """Return the dispatcher's hook for a call that matches no compiled version (the first)."""
    def first_call(*args, **kws):
        dispatcher = kernel.dispatcher
        progress = _REPORT[0]
        with _LOCK:
            worker = _BACKGROUND.pop(dispatcher, None)
            if not kernel.ready and worker is not None and worker.poll() is None:
                if progress is not None:
                    progress(f'waiting for the background compile of {kernel.name} '
                             f'({kernel.use}; first run only) ...')
                worker.wait()
            _first_compile(kernel, progress)
        # This call's types convert to the compiled ones (the next calls find them directly).
        argument_types = [dispatcher.typeof_pyval(value) for value in args]
        for signature, result in dispatcher.overloads.items():
            if len(signature) == len(argument_types) and all(
                    dispatcher.typingctx.can_convert(actual, formal) is not None
                    for actual, formal in zip(argument_types, signature)):
                return result.entry_point
        dispatcher._explain_matching_error(*args, **kws)  # raises TypeError
        raise TypeError(f'{kernel.name}: no compiled version takes {argument_types}')

    return first_call


def _first_compile(kernel, progress):
    """Make ``kernel`` ready, saying so when it compiles (not when it loads from the cache)."""
    compiling = [callee for callee in _in_order([kernel])
                 if not callee.ready and not _cached(callee)]
    if not compiling or progress is None:
        _ready(kernel)
        return
    started = time.monotonic()
    names = ', '.join(callee.name for callee in compiling)
    progress(f'{COMPILING_MESSAGE}: {names} ({kernel.use}) ...')
    heartbeat = _Heartbeat(progress)
    heartbeat.now(names)
    try:
        _ready(kernel)
    finally:
        heartbeat.stop()
    progress(f'  compiled in {time.monotonic() - started:.1f} s')


def _cores() -> int:
    if hasattr(os, 'sched_getaffinity'):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


def idle_cores(limit: int) -> int:
    """
    Return how many worker processes a few kernels are worth: the idle cores, 1 to ``limit``.

    Each worker costs numba's start-up (about 1.5 s of CPU): on a busy machine one process
    compiles three kernels sooner than two (12.5 against 15 s here, the other core taken).

    :param limit: the most to return.
    :return: cores minus the 1-minute load average, rounded, at least 1.
    """
    try:
        load = os.getloadavg()[0]
    except OSError:
        return 1
    return max(1, min(limit, round(_cores() - load)))


def import_kernel_modules() -> None:
    """Import every module of :data:`KERNEL_MODULES`, so that all kernels are registered."""
    for module in KERNEL_MODULES:
        importlib.import_module(module)


def precompile(progress=print, processes=None) -> int:
    """
    Compile every kernel of the package into numba's disk cache; return how many compiled.

    :param progress: a function of one line of text.
    :param processes: worker processes (None: one per core, at most 4).
    :return: the number of kernels compiled (0: all were cached).
    """
    import_kernel_modules()
    if processes is None:
        processes = min(4, _cores())
    return compile_kernels(None, progress, processes=processes, load=False)
