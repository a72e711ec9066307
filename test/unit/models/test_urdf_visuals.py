"""Every shipped robot's robot_description passes urdfdom's check_urdf and draws the arm:
visual and collision shapes from the robot file's geometry."""
from __future__ import annotations

import os
import subprocess
import sys
import sysconfig
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.paths import shipped_robots

CMEEL = Path(sysconfig.get_paths()['purelib']) / 'cmeel.prefix'


def check_urdf_binary() -> Path | None:
    """urdfdom's check_urdf as the pinocchio wheels ship it: the venv's bin wrapper, else the
    binary in the cmeel prefix (run with its lib/ on LD_LIBRARY_PATH)."""
    for p in (Path(sys.executable).parent / 'check_urdf', CMEEL / 'bin' / 'check_urdf'):
        if p.is_file():
            return p
    return None


def run_check_urdf(path: Path) -> subprocess.CompletedProcess:
    env = dict(os.environ)
    env['LD_LIBRARY_PATH'] = os.pathsep.join(
        [str(CMEEL / 'lib')] + ([env['LD_LIBRARY_PATH']] if env.get('LD_LIBRARY_PATH') else []))
    return subprocess.run([str(check_urdf_binary()), str(path)], capture_output=True,
                          text=True, timeout=60, env=env)


@pytest.fixture(params=sorted(shipped_robots()))
def urdf(request, tmp_path) -> Path:
    path = tmp_path / f'{request.param}.urdf'
    path.write_text(build_plant(request.param).urdf())
    return path


def test_check_urdf_is_installed():
    assert check_urdf_binary() is not None, 'check_urdf not found (pinocchio wheel)'


def test_urdf_passes_check_urdf(urdf):
    out = run_check_urdf(urdf)
    assert out.returncode == 0, out.stdout + out.stderr
    assert 'Successfully Parsed XML' in out.stdout


def test_every_link_with_mass_or_length_has_a_visual_and_a_collision(urdf):
    root = ET.parse(urdf).getroot()
    drawn = 0
    for link in root.iter('link'):
        mass = link.find('inertial/mass')
        if mass is not None and float(mass.get('value')) > 1e-6:
            assert link.find('visual/geometry') is not None, link.get('name')
            assert len(link.findall('visual')) == len(link.findall('collision'))
        drawn += link.find('visual') is not None
    assert drawn >= 2


def test_tudora3_segments_are_boxes_of_the_beam_section():
    root = ET.fromstring(build_plant('tudora3').urdf())
    links = {lk.get('name'): lk for lk in root.iter('link')}
    for name, width, thick in (('upper_arm', 0.06, 0.0047), ('forearm', 0.04, 0.00337)):
        lengths = []
        for k in range(1, 6):
            box = links[f'{name}_seg{k}'].find('visual/geometry/box')
            length, t, w = (float(v) for v in box.get('size').split())
            assert (t, w) == pytest.approx((thick, width))
            lengths.append(length)
        root_box = links[name].find('visual/geometry/box')
        lengths.append(float(root_box.get('size').split()[0]))
        assert sum(lengths) == pytest.approx(0.5)      # the whole beam, Δ/2 at both ends
    # the payload as a sphere on the last forearm segment
    assert links['forearm_seg5'].find('visual/geometry/sphere') is not None
    assert np.isclose(float(links['turret'].find('visual/geometry/cylinder').get('length')),
                      0.2)
