"""A real browser against the simulated graph: Debian's chromium, headless, driven by selenium
through /usr/bin/chromedriver (nothing downloaded).

The graph is the simulated rig of config/sim_graph.yaml (sim in lockstep, sequencer, controller)
plus the actuation node on its dry-run backend and the console, each started as a user does. The
test loads the page, sees the plots' data advance, switches the controller, presses e-stop and
sees the actuation node latch (on the page, from the node's /diagnostics, and in the node's own
log), releases it, and saves a screenshot (``GASTRO_CONSOLE_SCREENSHOT=path`` also copies it
there: that is how docs/console.png was made).

Without chromium and chromium-driver the test skips saying so; with CI=true it fails instead
(.ci/run installs both).
"""

from __future__ import annotations

import os
import re
import shutil
from pathlib import Path

import pytest
import yaml

from gastro_testing.processes import NodeProcess, isolated_ros_env, wait_for

pytestmark = pytest.mark.ros
CHROMIUM = Path('/usr/bin/chromium')
CHROMEDRIVER = Path('/usr/bin/chromedriver')
ROOT = Path(__file__).resolve().parents[3]


def _browser_or_skip() -> None:
    missing = [str(p) for p in (CHROMIUM, CHROMEDRIVER) if not p.exists()]
    if missing:
        reason = (f'no browser: {", ".join(missing)} missing (apt-get install chromium '
                  'chromium-driver)')
        if os.environ.get('CI') == 'true':
            pytest.fail(f'{reason}; with CI=true the browser test must run')
        pytest.skip(reason)


def _overlay(path: Path) -> Path:
    path.write_text(yaml.safe_dump({
        '/**/sim': {'ros__parameters': {'max_duration_s': 900.0}},
        '/**/actuation': {'ros__parameters': {'backend': 'dry_run'}},
        '/**/console': {'ros__parameters': {'port': 0, 'host': '127.0.0.1'}},
    }))
    return path


def test_console_in_a_real_browser(tmp_path):
    _browser_or_skip()
    from selenium import webdriver
    from selenium.webdriver.chrome.options import Options
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import Select

    env = isolated_ros_env()
    env['SE_OFFLINE'] = 'true'   # selenium must never fetch a driver or a browser
    params = ['--ros-args', '-r', '__ns:=/gastro', '--params-file',
              str(ROOT / 'config' / 'sim_graph.yaml'), '--params-file',
              str(_overlay(tmp_path / 'overlay.yaml'))]
    nodes = {name: NodeProcess(package, executable, *params, env=env,
                               log_path=tmp_path / f'{name}.log')
             for name, package, executable in (
                 ('console', 'gastro_console', 'console'),
                 ('actuation', 'gastro_actuation', 'actuation'),
                 ('controller', 'gastro_control', 'controller'),
                 ('sequencer', 'gastro_sequencer', 'sequencer'),
                 ('sim', 'gastro_sim', 'sim'))}
    driver = None
    try:
        for node in nodes.values():
            node.start()
        address: list[str] = []

        def console_address() -> bool:
            found = re.search(r'console: serving (http://\S+)', nodes['console'].output())
            if found:
                address.append(found.group(1))
            return bool(found) or not nodes['console'].running()
        assert wait_for(console_address, timeout_s=60.0) and address, nodes['console'].output()

        options = Options()
        options.binary_location = str(CHROMIUM)
        for argument in ('--headless=new', '--no-sandbox', '--disable-gpu',
                         '--disable-dev-shm-usage', '--window-size=1400,1400',
                         '--no-first-run', '--disable-extensions'):
            options.add_argument(argument)
        driver = webdriver.Chrome(service=Service(executable_path=str(CHROMEDRIVER)),
                                  options=options)
        driver.get(address[0])
        assert 'does not replace the' in driver.find_element(By.ID, 'hardware-estop-note').text

        def js(expression: str):
            return driver.execute_script(f'return {expression};')

        def text(element_id: str) -> str:
            return driver.find_element(By.ID, element_id).text

        def logs() -> str:
            return '\n'.join(f'--- {n}\n{p.output()[-1500:]}' for n, p in nodes.items())

        # the plots' data advance (sim time, from the lockstep graph)
        assert wait_for(lambda: (js('window.gastroConsole.rows') or 0) > 30,
                        timeout_s=120.0), logs()
        first_t = js('window.gastroConsole.lastT')
        assert wait_for(lambda: js('window.gastroConsole.lastT') > first_t + 1.0,
                        timeout_s=60.0), logs()
        assert 'sim time' in text('time')

        # every control enabled once its node is seen (the recorder is not in this graph)
        assert wait_for(lambda: driver.find_element(By.ID, 'action-estop').is_enabled() and
                        driver.find_element(By.ID, 'action-controller').is_enabled(),
                        timeout_s=30.0), logs()
        record = driver.find_element(By.ID, 'action-record_start')
        assert not record.is_enabled()
        assert 'node /gastro/recorder is not running' in text('reason-record')

        # switch the controller
        Select(driver.find_element(By.ID, 'controller-choice')).select_by_value('pd')
        driver.find_element(By.ID, 'action-controller').click()
        assert wait_for(lambda: 'done' in text('reply-controller'), timeout_s=30.0), \
            text('reply-controller')
        assert wait_for(lambda: text('controller-state').startswith('pd'), timeout_s=30.0), \
            text('controller-state')

        # e-stop: the actuation node latches
        driver.find_element(By.ID, 'action-estop').click()
        assert wait_for(lambda: 'emergency stop latched' in text('reply-estop'),
                        timeout_s=30.0), text('reply-estop')
        assert wait_for(lambda: text('estop-state').startswith('latched'), timeout_s=30.0), \
            text('estop-state')
        assert 'emergency stop latched' in nodes['actuation'].output()
        assert wait_for(lambda: 'e-stop' in text('alarms'), timeout_s=30.0)
        if os.environ.get('GASTRO_CONSOLE_SCREENSHOT'):
            # for the README: a picture with a few seconds of the wave in it
            wait_for(lambda: js('window.gastroConsole.lastT') > 25.0, timeout_s=60.0)
        screenshot = tmp_path / 'console.png'
        driver.save_screenshot(str(screenshot))
        assert screenshot.stat().st_size > 10_000
        if os.environ.get('GASTRO_CONSOLE_SCREENSHOT'):
            shutil.copy(screenshot, os.environ['GASTRO_CONSOLE_SCREENSHOT'])

        # release
        driver.find_element(By.ID, 'action-estop_release').click()
        assert wait_for(lambda: 'released' in text('reply-estop'), timeout_s=30.0)
        assert wait_for(lambda: text('estop-state') == 'released', timeout_s=30.0), \
            text('estop-state')
        assert all(node.running() for node in nodes.values()), logs()
    finally:
        if driver is not None:
            driver.quit()
        for node in reversed(list(nodes.values())):
            node.stop()
