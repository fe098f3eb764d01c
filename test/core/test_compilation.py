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
The kernel registry: one compiled version per kernel, compiled once and visibly, on demand.

The subprocess tests point numba at an empty cache of their own (``NUMBA_CACHE_DIR``), as a new
install has, and read what a program is told while it compiles.
"""

import os
from pathlib import Path
import re
import subprocess
import sys
import textwrap

from inverse_dynamics.mathematics import compilation
from inverse_dynamics.mathematics.dynamics import (
    inverse_dynamics, inverse_dynamics_batch, mass_and_coriolis, prepare)
from inverse_dynamics.mathematics.kernels import _rnea_batch, _saturated_rnea, gather_finite
from inverse_dynamics.robot_files.params_file import load_model
import numpy as np
import pytest
from support import CONFIG, ROOT

PACKAGE = ROOT / 'inverse_dynamics'
SEED = load_model(CONFIG / 'seed_robot.yaml')


def _run(code, cache: Path):
    """Run ``code`` in a new interpreter on the numba cache ``cache``; return its stdout."""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache), PYTHONPATH=str(ROOT))
    result = subprocess.run([sys.executable, '-c', textwrap.dedent(code)], capture_output=True,
                            text=True, env=env, timeout=300)
    assert result.returncode == 0, result.stderr
    return result.stdout


def _without_times(text):
    """Return ``text`` with its times as T and without the lines a slow compile adds."""
    lines = [line for line in text.splitlines(keepends=True)
             if not line.startswith('  ... still compiling ')]
    return re.sub(r'\d+\.\d s', 'T s', ''.join(lines))


def test_every_module_that_registers_kernels_is_listed():
    registering = sorted(
        '.'.join(path.relative_to(ROOT).with_suffix('').parts)
        for path in PACKAGE.rglob('*.py')
        if 'register_kernels(' in path.read_text() and path.name != 'compilation.py')
    assert registering == sorted(compilation.KERNEL_MODULES)


def test_each_kernel_has_one_version_for_read_only_and_writable_inputs():
    compilation.compile_kernels(['joint states', 'batches', 'one state'])
    q = np.linspace(-1.0, 1.0, 6)
    frozen = q.copy()
    frozen.flags.writeable = False
    for state in (q, frozen):
        mass_and_coriolis(SEED, state, state)
        inverse_dynamics_batch(SEED, np.tile(state, (3, 1)), np.zeros((3, 6)),
                               np.zeros((3, 6)))
        prepare(SEED).saturated_inverse_dynamics(state, state, state, state, np.empty(6),
                                                 np.zeros(6, dtype=bool))
    for kernel in (_saturated_rnea, _rnea_batch, gather_finite):
        assert len(kernel.signatures) == 1, kernel.signatures


def test_a_type_outside_the_signature_is_an_error_not_a_second_compile():
    compilation.compile_kernels(['joint states'])
    with pytest.raises(TypeError, match='No matching definition'):
        gather_finite(np.zeros(3), np.arange(3), np.empty(3))  # an ndarray, not array.array
    assert len(gather_finite.signatures) == 1


def test_unknown_uses_are_named():
    with pytest.raises(ValueError, match=r'unknown kernel uses: no such use \(registered: '):
        compilation.compile_kernels(['no such use'])


def test_results_do_not_depend_on_the_inputs_being_read_only():
    q = np.array([0.3, -0.2, 0.1, 0.5, -0.4, 0.2])
    frozen = q.copy()
    frozen.flags.writeable = False
    np.testing.assert_array_equal(inverse_dynamics(SEED, q, q, q),
                                  inverse_dynamics(SEED, frozen, frozen, frozen))


def test_a_first_compile_says_what_compiles_and_a_cached_run_says_nothing(tmp_path):
    code = """
        from inverse_dynamics.mathematics import compilation, differentiation, dynamics
        compilation.compile_kernels(['joint states'], progress=print)
    """
    first = _run(code, tmp_path)
    assert _without_times(first) == (
        'compiling numba kernels (first run only: cached on disk afterwards): 3 for joint '
        'states ...\n'
        '  1/3 gather_finite (joint states)\n'
        '  2/3 _saturated_rnea (joint states)\n'
        '  3/3 _difference (joint states)\n'
        '  compiled 3 kernels in T s\n')
    assert _run(code, tmp_path) == ''


def test_a_first_call_compiles_its_kernel_only_and_says_so(tmp_path):
    code = """
        import numpy as np
        from inverse_dynamics.mathematics import compilation
        from inverse_dynamics.offline.profiles import summarize
        compilation.report_compiles(print)
        summarize(np.arange(3.0), np.ones((3, 2)), np.ones((3, 2)), np.full(2, np.inf))
        print('cached:', [use for use in compilation.uses() if compilation.kernels_cached([use])])
    """
    assert _without_times(_run(code, tmp_path)) == (
        'compiling numba kernels (first run only: cached on disk afterwards): _summary_pass '
        '(profile summary) ...\n'
        '  compiled in T s\n'
        "cached: ['profile summary']\n")


def test_worker_processes_fill_the_cache_callees_first(tmp_path):
    code = """
        from inverse_dynamics.mathematics import compilation
        import inverse_dynamics.offline.bags, inverse_dynamics.offline.profiles
        compilation.compile_kernels(['bag reader', 'profile summary'], progress=print,
                                    processes=2, load=False)
        print('cached:', compilation.kernels_cached(['bag reader', 'profile summary']))
    """
    lines = _without_times(_run(code, tmp_path)).splitlines()
    assert lines[0] == ('compiling numba kernels (first run only: cached on disk afterwards): '
                        '3 for bag reader, profile summary, in 2 processes ...')
    started = sorted(re.sub(r'; process [12]\)$', ')', line) for line in lines[1:]
                     if re.match(r'  \d/3 ', line))
    assert started == ['  1/3 _parse_joint_state_cdr (bag reader)',
                       '  2/3 _same_names (bag reader)', '  3/3 _summary_pass (profile summary)']
    assert lines[-2] == '  compiled 3 kernels in T s'
    assert lines[-1] == 'cached: True'


def test_a_background_compile_is_waited_for_and_then_loaded(tmp_path):
    code = """
        import numpy as np
        from inverse_dynamics.mathematics import compilation
        from inverse_dynamics.offline.profiles import summarize
        worker = compilation.compile_in_background(['profile summary'], progress=print)
        print('again:', compilation.compile_in_background(['profile summary']))
        worker.wait()
        compilation.report_compiles(print)
        summarize(np.arange(3.0), np.ones((3, 2)), np.ones((3, 2)), np.full(2, np.inf))
        print('exit code', worker.returncode)
    """
    output = _run(code, tmp_path)
    assert re.fullmatch(
        r'compiling numba kernels \(first run only: cached on disk afterwards\): 1 for profile '
        r'summary in a background process \(pid \d+\), ready for their first use\n'
        r'again: None\n'
        r'exit code 0\n', output), output
