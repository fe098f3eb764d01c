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
identify_dynamics writes collision thresholds: --collision-sigmas x the held-out residual sigma.

The planar arm of config/planar_2r.yaml with drives, along an excitation the tool writes, its
efforts with 0.05 N m of noise. Reference: the identified file's model on the held-out last
20 % of the samples (the same completed recording), its RMS effort error by numpy.
"""

from inverse_dynamics import (
    complete, inverse_dynamics_batch, load_model, model_from_parameters, model_to_parameters,
    read_recording, write_csv)
from inverse_dynamics.tools.identify_dynamics import COLLISION_SIGMAS, main
import numpy as np
import pytest
from support import CONFIG

PLANAR = str(CONFIG / 'planar_2r.yaml')
SIGMA = 0.05  # [N m]


@pytest.fixture(scope='module')
def measured(tmp_path_factory):
    directory = tmp_path_factory.mktemp('thresholds')
    excitation = directory / 'excitation.csv'
    assert main(['--params-file', PLANAR, '--excite', str(excitation), '--duration', '20',
                 '--rate', '50']) == 0
    tree = model_to_parameters(load_model(PLANAR))
    for name in ('shoulder', 'elbow'):
        tree[name]['armature'] = 0.05
        tree[name]['friction'] = {'viscous': 0.3, 'coulomb': 0.4}
    true = model_from_parameters(tree, 'true robot')
    recording = read_recording(excitation, true.joint_names)
    tau = inverse_dynamics_batch(true, recording.position, recording.velocity,
                                 recording.acceleration)
    tau += np.random.default_rng(3).normal(scale=SIGMA, size=tau.shape)
    path = directory / 'measured.csv'
    write_csv(path, recording.time, {
        f'{kind}.{name}': values[:, index] for kind, values in (
            ('position', recording.position), ('effort', tau))
        for index, name in enumerate(true.joint_names)})
    return directory, path


def held_out_rms(model, path):
    recording = complete(read_recording(path, model.joint_names))
    split = recording.samples - max(1, int(round(0.2 * recording.samples)))
    rows = slice(split, None)
    predicted = inverse_dynamics_batch(model, recording.position[rows], recording.velocity[rows],
                                       recording.acceleration[rows])
    return np.sqrt(np.mean(np.square(predicted - recording.effort[rows]), axis=0))


def test_the_thresholds_are_the_stated_multiple_of_the_held_out_residual(measured, capsys):
    directory, path = measured
    output = directory / 'identified.yaml'
    assert main(['--params-file', PLANAR, str(path), '--output', str(output)]) == 0
    report = capsys.readouterr().out
    identified = load_model(output)
    thresholds = identified.collision_thresholds
    rms = held_out_rms(identified, path)
    np.testing.assert_allclose(thresholds, COLLISION_SIGMAS * rms, rtol=1e-9)
    # The noise is most of the residual: the thresholds are ~5 sigma.
    np.testing.assert_allclose(thresholds, COLLISION_SIGMAS * SIGMA, rtol=0.3)
    assert f'{COLLISION_SIGMAS:g} x RMS residual' in report
    assert (f'collision_threshold: {COLLISION_SIGMAS:g} x the identified RMS effort error on '
            'the validation data') in output.read_text()
    # Another multiple; 0 keeps the prior's (none).
    again = directory / 'three.yaml'
    assert main(['--params-file', PLANAR, str(path), '--output', str(again),
                 '--collision-sigmas', '3']) == 0
    np.testing.assert_allclose(load_model(again).collision_thresholds, 3.0 * rms, rtol=1e-9)
    none = directory / 'none.yaml'
    assert main(['--params-file', PLANAR, str(path), '--output', str(none),
                 '--collision-sigmas', '0']) == 0
    np.testing.assert_array_equal(load_model(none).collision_thresholds, [0.0, 0.0])
    capsys.readouterr()


@pytest.mark.parametrize('value', ['-1', 'nan', 'inf'])
def test_a_bad_multiple_is_one_line(measured, capsys, value):
    _, path = measured
    assert main(['--params-file', PLANAR, str(path), '--collision-sigmas', value]) == 1
    captured = capsys.readouterr()
    assert captured.out == ''
    assert captured.err == ('identify_dynamics: error: --collision-sigmas: must be a finite '
                            f'number >= 0, got {float(value)!r}\n')
