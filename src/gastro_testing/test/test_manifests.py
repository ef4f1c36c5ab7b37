"""Every package.xml declares what its code imports, and nothing its code does not use.

Runtime modules (``<pkg>/<pkg>/*.py``) count as exec dependencies; tests and benchmarks as test
dependencies (an exec dependency serves them too). Imports are read from the syntax tree, so an
import inside a function counts. ROS and rosdep keys for the Python distributions are mapped
below; anything else unknown fails, so a new dependency has to be named here and declared.
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

import pytest
from catkin_pkg.package import parse_package

ROOT = Path(__file__).resolve().parents[3]
PACKAGE_DIRS = sorted(p.parent for p in (ROOT / 'src').glob('*/package.xml'))
WORKSPACE = {p.name for p in PACKAGE_DIRS}

#: import name -> package.xml key (rosdep key for Python distributions)
IMPORT_KEYS = {
    'numpy': 'python3-numpy', 'scipy': 'python3-scipy', 'yaml': 'python3-yaml',
    'matplotlib': 'python3-matplotlib', 'smbus2': 'python3-smbus2', 'rosbags': 'python3-rosbags',
    'mcap': 'python3-mcap', 'lz4': 'python3-lz4', 'zstandard': 'python3-zstandard',
    'numba': 'python3-numba', 'pytest': 'python3-pytest', 'catkin_pkg': 'python3-catkin-pkg',
    'aiohttp': 'python3-aiohttp', 'foxglove': 'python3-foxglove-sdk-pip',
    'selenium': 'python3-selenium',
    'distributed': 'python3-distributed',
}
#: ROS packages imported under their own name
ROS_PACKAGES = {
    'rclpy', 'rcl_interfaces', 'builtin_interfaces', 'diagnostic_msgs', 'sensor_msgs', 'std_msgs',
    'std_srvs', 'trajectory_msgs', 'rosgraph_msgs', 'ament_index_python', 'geometry_msgs',
}
#: declared without an import, and why
USED_WITHOUT_IMPORT = {
    # the tests' ros2 run and the launcher need the graph's executables from these packages
    ('gastro_testing', 'test'): set(),
}


def imports_of(paths: list[Path]) -> set[str]:
    names: set[str] = set()
    for path in paths:
        tree = ast.parse(path.read_text(encoding='utf-8'), filename=str(path))
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                names.update(alias.name.split('.')[0] for alias in node.names)
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names.add(node.module.split('.')[0])
    return names


def keys_for(names: set[str], own: str) -> tuple[set[str], set[str]]:
    """(package.xml keys for ``names``, names with no known key)."""
    keys, unknown = set(), set()
    for name in names - set(sys.stdlib_module_names) - {own, '__future__'}:
        if name in WORKSPACE or name in ROS_PACKAGES:
            keys.add(name)
        elif name in IMPORT_KEYS:
            keys.add(IMPORT_KEYS[name])
        else:
            unknown.add(name)
    return keys, unknown


@pytest.mark.parametrize('package_dir', PACKAGE_DIRS, ids=lambda p: p.name)
def test_package_xml_matches_the_imports(package_dir: Path) -> None:
    name = package_dir.name
    package = parse_package(package_dir / 'package.xml')
    exec_keys = {d.name for d in package.exec_depends} | {d.name for d in package.run_depends}
    test_keys = {d.name for d in package.test_depends}
    runtime = sorted((package_dir / name).rglob('*.py'))
    support = sorted((package_dir / 'test').rglob('*.py')) + sorted(
        (package_dir / 'bench').rglob('*.py'))
    runtime_keys, runtime_unknown = keys_for(imports_of(runtime), name)
    support_keys, support_unknown = keys_for(imports_of(support), name)
    assert not runtime_unknown | support_unknown, (
        f'{name}: imports with no package.xml key known to this test: '
        f'{sorted(runtime_unknown | support_unknown)} (add them to IMPORT_KEYS)')
    problems = []
    if missing := runtime_keys - exec_keys:
        problems.append(f'runtime code imports {sorted(missing)}: add <exec_depend>')
    if missing := support_keys - exec_keys - test_keys:
        problems.append(f'tests/benchmarks import {sorted(missing)}: add <test_depend>')
    if unused := exec_keys - runtime_keys - USED_WITHOUT_IMPORT.get((name, 'exec'), set()):
        problems.append(f'<exec_depend> {sorted(unused)} never imported by the runtime code')
    if unused := test_keys - support_keys - USED_WITHOUT_IMPORT.get((name, 'test'), set()):
        problems.append(f'<test_depend> {sorted(unused)} never imported by tests/benchmarks')
    if misplaced := test_keys & runtime_keys:
        problems.append(f'{sorted(misplaced)} imported at run time but only a <test_depend>')
    assert not problems, f'{name}/package.xml: ' + '; '.join(problems)


def test_no_runtime_package_depends_on_the_test_package() -> None:
    for package_dir in PACKAGE_DIRS:
        package = parse_package(package_dir / 'package.xml')
        assert 'gastro_testing' not in {d.name for d in package.exec_depends}, package_dir.name


def test_no_runtime_package_holds_a_fake() -> None:
    """Fakes, synthetic data and test helpers live in gastro_testing only."""
    offenders = []
    for package_dir in PACKAGE_DIRS:
        if package_dir.name == 'gastro_testing':
            continue
        for path in (package_dir / package_dir.name).rglob('*.py'):
            text = path.read_text(encoding='utf-8')
            if any(word in path.stem for word in ('fake', 'synthetic', 'testing')) or (
                    'gastro_testing' in imports_of([path])):
                offenders.append(str(path.relative_to(ROOT)))
            if "declare_parameter('fake_" in text:
                offenders.append(f'{path.relative_to(ROOT)} (a fake_* parameter)')
    assert not offenders, offenders
