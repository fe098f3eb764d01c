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
Packaging: the colcon (ament_python) install layout that ``ros2 run`` relies on, and pip.

Both build a copy of the source tree in pytest's temporary directory, so a test run never
writes into the tree. The installed programs run from the install tree (``PYTHONPATH`` set as
colcon's setup scripts set it), not from the editable development install.
"""

import importlib.util
import json
import os
from pathlib import Path
import selectors
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import seed_case

pytestmark = pytest.mark.dds
ROOT = Path(__file__).resolve().parents[2]
PACKAGE = 'inverse_dynamics'
EXECUTABLES = ('inverse_dynamics_node', 'compute_torques', 'urdf_to_params', 'torque_profile',
               'identify_dynamics', 'simulate_arm')
SEED_POSITION = ','.join(repr(value) for value in seed_case.Q.tolist())
SEED_VELOCITY = ','.join(repr(value) for value in seed_case.QD.tolist())
TIMEOUT = 120.0
START_TIMEOUT = 180.0  # [s] from start to 'subscribed to', a first start's compile included
COMPILING = 'compiling numba kernels (first run only: cached on disk afterwards)'
# What the node compiles before it starts (the rest compiles in a background process).
COMPILING_NODE = f'{COMPILING}: 3 for joint states ...'


def _copy_source(destination: Path) -> Path:
    ignored = shutil.ignore_patterns('.*', 'build', 'install', 'log', '__pycache__',
                                     '*.egg-info', '*.nbi', '*.nbc')
    shutil.copytree(ROOT, destination, ignore=ignored)
    return destination


def _run(command, env=None, cwd=None, timeout=TIMEOUT):
    result = subprocess.run([str(part) for part in command], capture_output=True, text=True,
                            env=env, cwd=cwd, timeout=timeout)
    assert result.returncode == 0, f'{command} failed:\n{result.stdout}\n{result.stderr}'
    return result


def _environment(python_path: Path) -> dict:
    """Return an environment that imports the package from ``python_path`` only."""
    env = dict(os.environ)
    env['PYTHONPATH'] = str(python_path)
    env.pop('AMENT_PREFIX_PATH', None)
    # The node is started: DDS stays on this machine, on make test's domain or one of its own.
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env.setdefault('ROS_DOMAIN_ID', str(11 + os.getpid() % 9))
    return env


def _check_compute_torques(program: Path, parameters_file: Path, env: dict):
    result = _run([program, '--params-file', parameters_file, f'--position={SEED_POSITION}',
                   f'--velocity={SEED_VELOCITY}', '--json'], env=env)
    output = json.loads(result.stdout)
    np.testing.assert_allclose(output['tau'], seed_case.C_QD_PLUS_G, rtol=0, atol=1e-8)
    _run([program, '--help'], env=env)
    return result.stderr


def _check_torque_profile(program: Path, parameters_file: Path, directory: Path, env: dict):
    """Run the installed torque_profile on a small plan; return its stderr."""
    plan = directory / 'plan.csv'
    names = [f'position.joint{number}' for number in range(1, 7)]
    plan.write_text(f'time,{",".join(names)}\n' + ''.join(
        f'{0.01 * row},{",".join(str(0.1 * row + joint) for joint in range(6))}\n'
        for row in range(20)))
    result = _run([program, '--params-file', parameters_file, plan], env=env)
    rows = [line.split()[0] for line in result.stdout.splitlines()
            if line.split()[0][5:].isdigit()]
    assert rows == [f'joint{number}' for number in range(1, 7)], result.stdout
    return result.stderr


def _check_imported_from(python_path: Path, env: dict):
    # Run outside the source tree: `python -c` puts the working directory first on sys.path.
    result = _run([sys.executable, '-c', f'import {PACKAGE}; print({PACKAGE}.__file__)'],
                  env=env, cwd=python_path)
    assert Path(result.stdout.strip()).resolve().is_relative_to(python_path.resolve())


def _check_node_finds_default_robot(program: Path, share: Path, env: dict):
    """Start the installed node without parameters; it must load the installed seed robot."""
    env = dict(env)
    process = subprocess.Popen([str(program), '--ros-args', '-r',
                                f'__ns:=/packaging_test_{os.getpid()}'],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=env,
                               text=True)
    lines = []
    try:
        # A fresh install has no numba cache: its first start compiles the kernels, which on a
        # loaded 2-core machine has taken over 30 s (how long is the benchmarks' figure, not
        # this test's); select() bounds each wait, so a node that hangs still fails here.
        deadline = time.monotonic() + START_TIMEOUT
        with selectors.DefaultSelector() as selector:
            selector.register(process.stdout, selectors.EVENT_READ)
            while selector.select(timeout=max(0.0, deadline - time.monotonic())):
                line = process.stdout.readline()
                if not line:
                    break
                lines.append(line)
                if 'subscribed to' in line:
                    break
        process.send_signal(signal.SIGINT)
        lines.append(process.communicate(timeout=30.0)[0])
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
    output = ''.join(lines)
    assert process.returncode == 0, output
    assert f'using the default robot {share / "config" / "seed_robot.yaml"}' in output
    return output


def test_colcon_build_layout(tmp_path):
    source = _copy_source(tmp_path / 'src' / PACKAGE)
    install = tmp_path / 'install'
    _run([sys.executable, '-m', 'colcon', '--log-base', tmp_path / 'log', 'build',
          '--base-paths', source, '--build-base', tmp_path / 'build', '--install-base',
          install, '--packages-select', PACKAGE], cwd=tmp_path)
    prefix = install / PACKAGE
    for name in EXECUTABLES:
        program = prefix / 'lib' / PACKAGE / name
        assert program.is_file() and os.access(program, os.X_OK), program
    share = prefix / 'share' / PACKAGE
    assert (share / 'config' / 'seed_robot.yaml').read_bytes() == \
        (ROOT / 'config' / 'seed_robot.yaml').read_bytes()
    assert (share / 'package.xml').is_file()
    assert (prefix / 'share' / 'ament_index' / 'resource_index' / 'packages' / PACKAGE).is_file()
    site_packages = next(prefix.glob('lib/python*/site-packages'))
    env = _environment(site_packages)
    _check_imported_from(site_packages, env)
    # A fresh install compiles the kernels once, and says so (first start only).
    compute_torques = prefix / 'lib' / PACKAGE / 'compute_torques'
    assert COMPILING in _check_compute_torques(compute_torques, share / 'config' /
                                               'seed_robot.yaml', env)
    assert COMPILING not in _check_compute_torques(compute_torques, share / 'config' /
                                                   'seed_robot.yaml', env)
    # Found next to the installed package, and through the ament index as `ros2 run` sees it.
    _check_node_finds_default_robot(prefix / 'lib' / PACKAGE / 'inverse_dynamics_node', share,
                                    env)
    env['AMENT_PREFIX_PATH'] = str(prefix)
    _check_node_finds_default_robot(prefix / 'lib' / PACKAGE / 'inverse_dynamics_node', share,
                                    env)


def _offline_wheel_build() -> bool:
    """Return whether this environment builds wheels without downloading build tools."""
    import setuptools

    major, minor = (int(part) for part in setuptools.__version__.split('.')[:2])
    return importlib.util.find_spec('wheel') is not None or (major, minor) >= (70, 1)


def test_pip_install_gives_console_scripts(tmp_path):
    source = _copy_source(tmp_path / 'src')
    target = tmp_path / 'target'
    command = [sys.executable, '-m', 'pip', 'install', '--quiet', '--disable-pip-version-check',
               '--no-deps', '--target', target, source]
    if _offline_wheel_build():
        command.insert(4, '--no-build-isolation')
    try:
        _run(command, timeout=TIMEOUT)
    except AssertionError as error:
        if '--no-build-isolation' not in command and 'setuptools' in str(error):
            pytest.fail('pip could not fetch its build tools (setuptools, wheel); install '
                        f'wheel in this environment to build offline:\n{error}')
        raise
    env = _environment(target)
    for name in EXECUTABLES:
        assert os.access(target / 'bin' / name, os.X_OK), name
    share = target / 'share' / PACKAGE
    _check_imported_from(target, env)
    # The node starts first on this install: it compiles what its joint_states path needs, and
    # says so, once; compute_torques compiles its own kernels on its first run, and only then.
    node = target / 'bin' / 'inverse_dynamics_node'
    assert COMPILING_NODE in _check_node_finds_default_robot(node, share, env)
    assert COMPILING in _check_compute_torques(target / 'bin' / 'compute_torques',
                                               share / 'config' / 'seed_robot.yaml', env)
    assert COMPILING not in _check_compute_torques(target / 'bin' / 'compute_torques',
                                                   share / 'config' / 'seed_robot.yaml', env)
    assert COMPILING_NODE not in _check_node_finds_default_robot(node, share, env)
    # The offline tools' own kernels (the CSV reader's, the summary's) are compiled on their
    # first run, with the same message, and only then.
    robot = share / 'config' / 'seed_robot.yaml'
    assert COMPILING in _check_torque_profile(target / 'bin' / 'torque_profile', robot,
                                              tmp_path, env)
    assert COMPILING not in _check_torque_profile(target / 'bin' / 'torque_profile', robot,
                                                  tmp_path, env)
    # --precompile compiles every kernel left, with progress; then all of them are cached, and
    # the node compiles nothing, not even in the background.
    lines = _run([node, '--precompile'], env=env, timeout=600).stdout.splitlines()
    assert lines[0].startswith(f'inverse_dynamics_node: {COMPILING}: '), lines
    assert lines[-1].startswith('inverse_dynamics_node: numba kernels compiled and cached in ')
    assert _run([node, '--precompile'], env=env).stdout == (
        'inverse_dynamics_node: every numba kernel is cached already (nothing to compile)\n')
    assert COMPILING not in _check_node_finds_default_robot(node, share, env)
    for name in EXECUTABLES:
        assert 'usage:' in _run([target / 'bin' / name, '--help'], env=env).stdout, name
