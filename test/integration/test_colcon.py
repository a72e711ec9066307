"""The package builds with colcon (from pip) and its nodes run from the install space.

Deselect with `-m "not colcon"` where colcon is not installed; CI installs it from
requirements-test.txt, so there it always runs.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from flexarm_nodes.paths import shipped_robots

pytestmark = [pytest.mark.colcon, pytest.mark.ros]

REPO = Path(__file__).resolve().parents[2]
SKIP = {'.venv', '.git', 'build', 'install', 'log', '__pycache__', '.pytest_cache',
        '.ruff_cache', 'runs', 'out'}


def colcon() -> str:
    exe = Path(sys.executable).parent / 'colcon'
    if not exe.exists():
        pytest.skip('colcon not installed (pip install -r requirements-test.txt)')
    return str(exe)


def copy_sources(dest: Path) -> None:
    def ignore(_dir, names):
        return [n for n in names if n in SKIP or n.endswith('.egg-info')]

    shutil.copytree(REPO, dest, ignore=ignore)


@pytest.fixture(scope='module')
def install_space(tmp_path_factory):
    exe = colcon()
    ws = tmp_path_factory.mktemp('colcon_ws')
    copy_sources(ws / 'src' / 'flexarm')
    env = dict(os.environ, PATH=f'{Path(sys.executable).parent}{os.pathsep}'
               f'{os.environ.get("PATH", "")}')
    r = subprocess.run([exe, 'build', '--base-paths', 'src'], cwd=ws, env=env,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    return ws / 'install'


def installed_env(install: Path) -> dict[str, str]:
    prefix = install / 'flexarm'
    site = next(prefix.glob('lib/python3*/site-packages'))
    env = {k: v for k, v in os.environ.items() if k != 'FLEXARM_CONFIG_DIR'}
    env['AMENT_PREFIX_PATH'] = os.pathsep.join(
        [str(prefix)] + [p for p in env.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p])
    env['PYTHONPATH'] = os.pathsep.join(
        [str(site)] + [p for p in env.get('PYTHONPATH', '').split(os.pathsep) if p])
    return env


def test_install_space_holds_scripts_and_config(install_space):
    prefix = install_space / 'flexarm'
    for script in ('plant_sim', 'flexarm'):
        assert (prefix / 'lib' / 'flexarm' / script).is_file()
    robots = {p.stem for p in (prefix / 'share' / 'flexarm' / 'config' / 'robots').glob('*.yaml')}
    assert robots == set(shipped_robots())
    assert (prefix / 'share' / 'ament_index' / 'resource_index' / 'packages' / 'flexarm').exists()
    assert (prefix / 'share' / 'flexarm' / 'package.xml').is_file()


def test_installed_package_is_imported_and_finds_its_robots(install_space, tmp_path):
    code = ('import flexarm_nodes, flexarm_nodes.paths as p, flexarm_studies; '
            'print(flexarm_nodes.__file__); print(p.config_dir()); print(flexarm_studies.__file__)')
    r = subprocess.run([sys.executable, '-c', code], env=installed_env(install_space),
                       cwd=tmp_path, capture_output=True, text=True, timeout=60)
    module, config, studies = r.stdout.split()
    assert module.startswith(str(install_space)) and studies.startswith(str(install_space))
    assert config == str(install_space / 'flexarm' / 'share' / 'flexarm' / 'config')


def test_installed_plant_sim_runs_and_rejects_bad_parameters(install_space, procs, tmp_path):
    plant_sim = str(install_space / 'flexarm' / 'lib' / 'flexarm' / 'plant_sim')
    env = installed_env(install_space)
    bad = procs.start('bad', [plant_sim, '--ros-args', '-p', 'sensor_rate:=0.0'], env=env)
    assert bad.proc.wait(timeout=60) == 2
    lines = [ln for ln in procs.log_text('bad').splitlines() if ln.strip()]
    assert lines == ['plant_sim: sensor_rate = 0.0 out of range [1, 10000] Hz']
    ok = procs.start('ok', [plant_sim, '--ros-args', '-p', 'robot:=piezo_link', '-p',
                            'clock_mode:=freerun', '-p', 'stop_after:=0.5'], env=env)
    assert ok.proc.wait(timeout=60) == 0
    assert 'piezo_link: freerun' in procs.log_text('ok')


def test_colcon_test_runs_the_package_tests_and_reports_results(install_space):
    exe = colcon()
    ws = install_space.parent
    env = dict(os.environ, PATH=f'{Path(sys.executable).parent}{os.pathsep}'
               f'{os.environ.get("PATH", "")}')
    r = subprocess.run([exe, 'test', '--base-paths', 'src', '--pytest-args',
                        'test/unit/sim/test_config.py', '-q'], cwd=ws, env=env,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    res = subprocess.run([exe, 'test-result', '--all'], cwd=ws, env=env,
                         capture_output=True, text=True, timeout=60)
    assert res.returncode == 0 and '0 failures' in res.stdout
