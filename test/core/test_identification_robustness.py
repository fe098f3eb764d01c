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
The physically consistent fit on any machine: the same result on every BLAS kernel, no crash.

Two defects of the first fit are pinned here: its iterates could reach a pseudo-inertia that is
singular to rounding (Cholesky still succeeding), and then ``np.linalg.inv`` raised; and whether
that happened depended on the BLAS kernel (OPENBLAS_CORETYPE=Haswell raised on the two cases of
identification_cases.py, Sandybridge on one). Here the cases run in subprocesses under two
kernels and two thread counts and must agree, and a seeded sweep of perturbed robots (the arms
in config/ and the UR5, noise from none to 0.1 N m) must fit every one to the noise level.
"""

import json
import os
from pathlib import Path
import subprocess
import sys

from identification_cases import CONFIG, perturbed, samples, ur5
from inverse_dynamics import load_model
from inverse_dynamics.offline.excitation import default_limits, excitation_trajectory
from inverse_dynamics.offline.identification import (
    identify, is_physical, regression_data, rms_errors)
import numpy as np
import pytest

SCRIPT = Path(__file__).resolve().parents[1] / 'identification_cases.py'
KERNELS = {'Haswell': ('avx2', 'fma'), 'Sandybridge': ('avx',)}  # and the CPU flags they need
THREADS = (1, 2)
# |pi_i - pi_i'| <= AGREEMENT max(|pi_i|, sigma_i) between any two environments (sigma_i: the
# prior term's scale of pi_i, so that parameters near zero are compared on their own scale)
AGREEMENT = 1e-6


def _cpu_flags():
    try:
        text = Path('/proc/cpuinfo').read_text()
    except OSError:
        return set()
    lines = [line for line in text.splitlines() if line.startswith('flags')]
    return set(lines[0].split(':', 1)[1].split()) if lines else set()


@pytest.fixture(scope='module')
def kernel_runs():
    """Run identification_cases.py under every kernel the CPU has and every thread count."""
    flags = _cpu_flags()
    kernels = [kernel for kernel, needed in KERNELS.items() if set(needed) <= flags]
    if len(kernels) < 2:
        pytest.skip(f'this CPU runs fewer than two of the OpenBLAS kernels {sorted(KERNELS)}')
    runs = {}
    for kernel in kernels:
        for threads in THREADS:
            environment = dict(os.environ, OPENBLAS_CORETYPE=kernel,
                               OPENBLAS_NUM_THREADS=str(threads))
            result = subprocess.run([sys.executable, str(SCRIPT)], env=environment,
                                    capture_output=True, text=True, timeout=600)
            assert result.returncode == 0, result.stderr
            runs[kernel, threads] = json.loads(result.stdout.strip().splitlines()[-1])
    return runs


def test_every_blas_kernel_and_thread_count_gives_the_same_parameters(kernel_runs):
    (reference_environment, reference), *others = kernel_runs.items()
    for name, case in reference.items():
        expected = np.array(case['parameters'])
        scale = np.maximum(np.abs(expected), np.array(case['scales']))
        for environment, run in others:
            found = np.array(run[name]['parameters'])
            worst = float(np.max(np.abs(found - expected) / scale))
            print(f'{name}: {environment} against {reference_environment}: {worst:.2g} '
                  f'({run[name]["solver"]})')
            assert worst <= AGREEMENT, (name, environment)
    for environment, run in kernel_runs.items():
        for name, case in run.items():
            assert case['warnings'] == [], (name, environment)


def test_the_realistic_ur5_case_fits_to_the_noise_level_on_every_kernel(kernel_runs):
    for environment, run in kernel_runs.items():
        assert max(run['ur5']['held_out_over_noise']) <= 1.1, environment


ROBOTS = {
    'planar_2r': lambda: load_model(CONFIG / 'planar_2r.yaml'),
    'seed_robot': lambda: load_model(CONFIG / 'seed_robot.yaml'),
    'seed_robot_rigid': lambda: load_model(CONFIG / 'seed_robot_rigid.yaml'),
    'ur5': ur5,
}
NOISE = (0.0, *np.geomspace(1e-4, 0.1, 7).tolist())  # [N m | N] of the robots of the sweep


@pytest.fixture(scope='module')
def excitations():
    """Return robot name -> (prior, excitation): 30 s at 100 Hz, half of it held out."""
    found = {}
    for name, load in ROBOTS.items():
        prior = load()
        found[name] = prior, excitation_trajectory(prior, 30.0, 100.0, default_limits(prior),
                                                   evaluations=30)
    return found


@pytest.mark.parametrize('robot', sorted(ROBOTS))
@pytest.mark.parametrize('case', range(len(NOISE)))
def test_a_perturbed_robot_is_identified_to_its_noise_level(excitations, robot, case):
    prior, excitation = excitations[robot]
    rng = np.random.default_rng([sorted(ROBOTS).index(robot), case])
    true = perturbed(prior, rng)
    sigma = NOISE[case]
    fitting, held_out = samples(true, excitation, rng, sigma, held_out=0.5)
    result = identify(prior, regression_data(prior, *fitting))
    assert result.warnings == ()
    assert is_physical(result.parameters, prior) is None
    error = rms_errors(result.model, *held_out)
    print(f'{robot} sigma {sigma:.2g}: held-out RMS {np.round(error, 6).tolist()} '
          f'({result.solver})')
    if sigma > 0.0:
        assert np.all(error <= 1.1 * sigma)
    else:
        # noise-free: the identified robot's efforts are the true ones, to the fit's tolerance
        efforts = np.sqrt(np.mean(np.square(held_out[3]), axis=0))
        assert np.all(error <= 1e-6 * efforts.max())
