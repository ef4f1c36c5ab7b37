"""A real browser against the simulated graph: Debian's chromium, headless, driven by selenium
through /usr/bin/chromedriver (nothing downloaded).

The graph is the simulated rig of config/sim_graph.yaml (sim in lockstep, sequencer, controller)
plus the actuation node on its dry-run backend and the console, each started as a user does.
First a page served from another origin (another local port) tries what any web page the
operator opens could: a form POST, a ``fetch`` without and with a preflight, reading the console
page (for its token), a WebSocket, and the Foxglove server (services on, even with its token)
and the SDK's own server behind its gate; each fails, and the actuation node (which logs every
e-stop call and release) shows nothing ran. Then the operator's page: it loads, the plots' data
advance, it switches the controller, presses e-stop and sees the actuation node latch (on the
page, from the node's /diagnostics, and in the node's own log), releases it through the confirm
dialog (dismissed once: nothing released), and saves a screenshot
(``GASTRO_CONSOLE_SCREENSHOT=path`` also copies it there: that is how docs/console.png was made).

Without chromium and chromium-driver the test skips saying so; with CI=true it fails instead
(.ci/run installs both).
"""

from __future__ import annotations

import functools
import http.server
import json
import os
import re
import shutil
import threading
import urllib.request
from pathlib import Path

import pytest
import yaml

from gastro_testing.processes import NodeProcess, isolated_ros_env, wait_for

pytestmark = pytest.mark.ros
CHROMIUM = Path('/usr/bin/chromium')
CHROMEDRIVER = Path('/usr/bin/chromedriver')
ROOT = Path(__file__).resolve().parents[3]


#: per plot, each x tick's (label, left px, right px) as drawn: its text in the axis font,
#: centred on the tick (uPlot's x axis)
TICK_LABELS = '''
  const ctx = document.createElement('canvas').getContext('2d');
  return window.gastroConsole.plots.map(({plot}) => {
    const axis = plot.axes[0];
    ctx.font = axis.font[0];
    return axis._splits.map((value, i) => {
      const label = String(axis._values[i]);
      const x = plot.valToPos(value, 'x');
      const half = ctx.measureText(label).width / 2;
      return [label, x - half, x + half];
    }).filter(([label, left, right]) => right >= 0 && left <= plot.bbox.width / devicePixelRatio);
  });
'''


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
        '/**/foxglove': {'ros__parameters': {'port': 0, 'services': True}},
    }))
    return path


#: the foreign page: each attempt writes what became of it into window.results
FOREIGN_PAGE = """<!doctype html><html><body>
<iframe name="sink" id="sink"></iframe>
<form id="form" method="POST" action="CONSOLE/api/action" enctype="text/plain" target="sink">
<input name='{"action": "estop", "pad": "' value='"}'></form>
<script>
window.results = {};
const consoleUrl = 'CONSOLE';
const note = (key) => (value) => { window.results[key] = String(value); };
document.getElementById('sink').onload = () => {
  if (window.formSent) window.results.form = 'answered (cross-origin: unreadable)'; };
window.formSent = true;
document.getElementById('form').submit();
fetch(consoleUrl + '/api/action', {method: 'POST', mode: 'no-cors',
  headers: {'Content-Type': 'text/plain'}, body: JSON.stringify({action: 'estop_release'})})
  .then((r) => note('fetch_no_cors')('sent, opaque ' + r.type), note('fetch_no_cors'));
fetch(consoleUrl + '/api/action', {method: 'POST', headers: {'Content-Type': 'application/json',
  'X-Gastro-Token': 'guessed'}, body: JSON.stringify({action: 'estop'})})
  .then((r) => note('fetch_json')('status ' + r.status), note('fetch_json'));
fetch(consoleUrl + '/').then((r) => r.text()).then(
  (t) => note('read_page')('read ' + t.length), note('read_page'));
const ws = new WebSocket(consoleUrl.replace('http', 'ws') + '/ws');
ws.onopen = () => { note('ws')('open'); ws.send(JSON.stringify(
  {op: 'action', id: 1, action: 'estop'})); };
ws.onclose = (event) => { if (!window.results.ws) note('ws')('closed ' + event.code); };
// the Foxglove server, even with its token known; and the SDK's own server behind the gate
for (const [key, url] of [['foxglove', 'FOXGLOVE'], ['internal', 'wss://127.0.0.1:INTERNAL/']]) {
  const fox = new WebSocket(url, ['foxglove.sdk.v1']);
  fox.onopen = () => note(key)('open');
  fox.onclose = (event) => { if (!window.results[key]) note(key)('closed ' + event.code); };
}
</script></body></html>"""


class _ForeignSite:
    """The foreign page on another local port (another origin), served from a thread."""

    def __init__(self, directory: Path) -> None:
        handler = functools.partial(_QuietHandler, directory=str(directory))
        self.server = http.server.ThreadingHTTPServer(('127.0.0.1', 0), handler)
        self.url = f'http://127.0.0.1:{self.server.server_address[1]}/foreign.html'
        self.thread = threading.Thread(target=self.server.serve_forever, daemon=True)
        self.thread.start()

    def close(self) -> None:
        self.server.shutdown()
        self.server.server_close()
        self.thread.join(timeout=5.0)


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, format: str, *args: object) -> None:  # noqa: A002 - the base's name
        pass


def test_console_in_a_real_browser(tmp_path):
    _browser_or_skip()
    from selenium import webdriver
    from selenium.common.exceptions import NoAlertPresentException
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
                 ('foxglove', 'gastro_console', 'foxglove'),
                 ('actuation', 'gastro_actuation', 'actuation'),
                 ('controller', 'gastro_control', 'controller'),
                 ('sequencer', 'gastro_sequencer', 'sequencer'),
                 ('sim', 'gastro_sim', 'sim'))}
    driver = None
    foreign = None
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

        def js(expression: str):
            return driver.execute_script(f'return {expression};')

        def logs() -> str:
            return '\n'.join(f'--- {n}\n{p.output()[-1500:]}' for n, p in nodes.items())

        # a page of another origin tries every way a page has; each fails
        console_origin = address[0].rstrip('/')
        foxglove: list[re.Match] = []

        def foxglove_address() -> bool:
            output = nodes['foxglove'].output()
            found = re.search(r'foxglove: serving (ws://\S+/\?token=\S+)', output)
            internal = re.search(r'internal server wss://127\.0\.0\.1:(\d+)', output)
            if found and internal:
                foxglove.extend((found, internal))
            return bool(foxglove) or not nodes['foxglove'].running()
        assert wait_for(foxglove_address, timeout_s=60.0) and foxglove, logs()
        (tmp_path / 'foreign.html').write_text(
            FOREIGN_PAGE.replace('CONSOLE', console_origin)
            .replace('FOXGLOVE', foxglove[0].group(1)).replace('INTERNAL', foxglove[1].group(1)))
        foreign = _ForeignSite(tmp_path)

        def estop_available() -> bool:
            # the attempts must meet a present actuation node, or "nothing ran" proves nothing
            with urllib.request.urlopen(f'{console_origin}/api/state', timeout=10) as reply:
                availability = json.load(reply)['availability']
            return all(availability[a]['available'] for a in ('estop', 'estop_release'))
        assert wait_for(estop_available, timeout_s=60.0, poll_s=0.2), logs()
        driver.get(foreign.url)
        assert wait_for(lambda: len(js('window.results') or {}) == 7, timeout_s=30.0), \
            js('window.results')
        results = js('window.results')
        assert results['form'].startswith('answered'), results       # it reached the console
        assert results['fetch_no_cors'].startswith('sent'), results  # and so did this
        assert results['fetch_json'].startswith('TypeError'), results  # the preflight refused
        assert results['read_page'].startswith('TypeError'), results   # the token stays unread
        assert results['ws'].startswith('closed'), results             # the upgrade refused
        assert results['foxglove'].startswith('closed'), results       # refused: foreign Origin
        assert results['internal'].startswith('closed'), results       # no browser trusts it
        assert 'refused a connection' in nodes['foxglove'].output()
        actuation_log = nodes['actuation'].output()
        assert 'emergency stop latched' not in actuation_log, actuation_log
        assert 'released' not in actuation_log, actuation_log

        driver.get(address[0])
        assert 'does not replace the' in driver.find_element(By.ID, 'hardware-estop-note').text

        def text(element_id: str) -> str:
            return driver.find_element(By.ID, element_id).text

        def alert():
            try:
                return driver.switch_to.alert
            except NoAlertPresentException:
                return None

        # the plots' data advance (sim time, from the lockstep graph)
        assert wait_for(lambda: (js('window.gastroConsole.rows') or 0) > 30,
                        timeout_s=120.0), logs()
        first_t = js('window.gastroConsole.lastT')
        assert wait_for(lambda: js('window.gastroConsole.lastT') > first_t + 1.0,
                        timeout_s=60.0), logs()
        assert 'sim time' in text('time')
        # time since the run began, the clock time in its tooltip, x ticks that never overlap
        # (measured in the page: each label's width in the axis font at its tick's position)
        assert re.fullmatch(r'\d+:\d\d\.\d since start \(sim time\)', text('time')), text('time')
        assert re.search(r'^clock time \d{4}-\d\d-\d\d \d\d:\d\d:\d\d\.\d+ UTC \(sim time\)',
                         driver.find_element(By.ID, 'time').get_attribute('title'))
        assert js('window.gastroConsole.lastT') < 3600.0   # since the start, not the epoch
        ticks = driver.execute_script(TICK_LABELS)
        assert ticks and all(len(plot) >= 2 for plot in ticks), ticks
        for plot in ticks:
            assert all(re.fullmatch(r'\d+:\d\d', label) for label, _, _ in plot), plot
            for (_, _, right), (_, left, _) in zip(plot, plot[1:]):
                assert right < left, f'x tick labels overlap: {plot}'
        # the favicon the page links to is served
        assert js("fetch(document.querySelector('link[rel=icon]').href)"
                  ".then(r => r.ok && r.headers.get('content-type').startsWith('image/'))")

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

        # release: a confirm dialog; dismissed, nothing is released
        driver.find_element(By.ID, 'action-estop_release').click()
        assert wait_for(lambda: alert() is not None, timeout_s=30.0), text('reply-estop')
        assert 'Release the emergency stop?' in alert().text
        alert().dismiss()
        assert wait_for(lambda: 'cancelled' in text('reply-estop'), timeout_s=30.0)
        assert text('estop-state').startswith('latched')
        assert 'released' not in nodes['actuation'].output()
        driver.find_element(By.ID, 'action-estop_release').click()
        assert wait_for(lambda: alert() is not None, timeout_s=30.0), text('reply-estop')
        alert().accept()
        assert wait_for(lambda: 'released' in text('reply-estop'), timeout_s=30.0)
        assert wait_for(lambda: text('estop-state') == 'released', timeout_s=30.0), \
            text('estop-state')
        assert all(node.running() for node in nodes.values()), logs()
    finally:
        if driver is not None:
            driver.quit()
        if foreign is not None:
            foreign.close()
        for node in reversed(list(nodes.values())):
            node.stop()
