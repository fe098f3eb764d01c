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
import math
import os
from pathlib import Path
import subprocess
import sys

from identification_cases import CONFIG, inconsistent_case, perturbed, samples, ur5
from inverse_dynamics import load_model
from inverse_dynamics.offline import physical_fit
from inverse_dynamics.offline.excitation import default_limits, excitation_trajectory
from inverse_dynamics.offline.identification import (
    identify, is_physical, regression_data, rms_errors)
from inverse_dynamics.offline.physical_fit import pseudo_inertia, pseudo_inertia_factor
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


def _thin_link(thickness):
    """Return a 2 kg link, flat along (1, 1, 1): its second moment there ``thickness`` kg m^2."""
    axes, _ = np.linalg.qr(np.array([[1.0, 1.0, 1.0], [1.0, -1.0, 0.0], [1.0, 1.0, -2.0]]).T)
    central = axes @ np.diag([thickness, 0.01, 0.02]) @ axes.T
    mass, com = 2.0, np.array([0.3, 0.05, 0.1])
    origin = np.trace(central) * np.eye(3) - central + mass * (
        com @ com * np.eye(3) - np.outer(com, com))
    return np.array([mass, *(mass * com), origin[0, 0], origin[0, 1], origin[1, 1],
                     origin[0, 2], origin[1, 2], origin[2, 2]])


def test_an_iterate_must_be_physical_with_a_margin_not_just_pass_cholesky():
    # np.linalg.cholesky succeeds on these pseudo-inertias, singular to rounding (as on the
    # iterate that made the first fit's np.linalg.inv raise); the fit's test refuses them
    for thickness in (1e-15, 1e-17, 2e-18):
        assert pseudo_inertia_factor(_thin_link(thickness)) is None, thickness
    for thickness in (1e-4, 1e-8):
        link = _thin_link(thickness)
        lower = pseudo_inertia_factor(link)
        np.testing.assert_allclose(lower @ lower.T, pseudo_inertia(link), rtol=0, atol=1e-14)
        assert np.all(np.diag(lower) > 0.0) and np.allclose(lower, np.tril(lower))
    link = _thin_link(1e-4)
    link[0] = -link[0]
    assert pseudo_inertia_factor(link) is None
    link[0] = math.nan
    assert pseudo_inertia_factor(link) is None


def test_a_fit_that_cannot_finish_returns_its_best_physical_iterate_and_says_why(monkeypatch):
    prior, fitting, _, _ = inconsistent_case()
    data = regression_data(prior, *fitting)
    monkeypatch.setattr(physical_fit, 'NEWTON_STEPS', 3)
    result = identify(prior, data)
    (warning,) = result.warnings
    assert warning.startswith('the physically consistent fit stopped early: 3 Newton steps '
                              'did not centre barrier weight ')
    assert warning.endswith('the result is its best physical iterate (after 3 Newton steps)')
    assert '\n' not in warning
    assert is_physical(result.parameters, prior) is None
    assert np.all(np.isfinite(result.parameters))


@pytest.mark.parametrize('weight', [0.0, -1.0, math.nan, math.inf])
def test_the_prior_weight_must_be_positive(weight):
    prior, fitting, _, _ = inconsistent_case()
    with pytest.raises(ValueError, match=f'^prior_weight: must be finite and > 0, got {weight}'):
        identify(prior, regression_data(prior, *fitting), prior_weight=weight)
