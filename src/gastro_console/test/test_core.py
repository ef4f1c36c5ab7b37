"""The console's pure core: display table, decimation, alarms, allow-list, view model."""

import math

import numpy as np
import pytest

from gastro_console.actions import (
    ALLOW_LIST,
    ActionRefused,
    AllowListError,
    ParameterSet,
    ServiceCall,
    check_allow_list,
    resolve,
)
from gastro_console.alarms import AlarmModel, DiagnosticSample, categorize
from gastro_console.ring import DisplayTable, RingBuffer, RingBufferError, min_max_decimate
from gastro_console.view import ClientCursor, ConsoleModel, RigView

RIG = RigView(channel_names=('pa1', 'pa2'), segment_of={'pa1': 'PA', 'pa2': 'PA'},
              pressure_max_pa=100e3, vacuum_min_pa=-80e3)


def test_ring_buffer_overwrites_the_oldest_and_counts_every_push():
    ring = RingBuffer(4, width=2)
    for k in range(6):
        ring.push(float(k), [k, -k])
    t, v, first_held = ring.since(0)
    assert first_held == 2 and list(t) == [2, 3, 4, 5] and list(v[:, 1]) == [-2, -3, -4, -5]
    t, _, _ = ring.since(4)
    assert list(t) == [4, 5]
    assert ring.since(6)[0].size == 0
    with pytest.raises(RingBufferError, match='2 values'):
        ring.push(7.0, [1.0])
    with pytest.raises(RingBufferError):
        RingBuffer(0)


def test_display_table_keeps_one_row_per_display_period_from_200_hz():
    table = DisplayTable(('a',), window_s=10.0, display_hz=30.0)
    kept = sum(table.add(k * 0.005, [k]) for k in range(2000))   # 10 s at 200 Hz
    # one row per 1/30 s: 200 Hz has no sample exactly on each boundary, so between 25 and 30 Hz
    assert 250 <= kept <= 301
    delta = table.since(0, table.generation)
    steps = np.diff(delta.t_s)
    assert steps.min() >= 1 / 30 * 0.999 and steps.max() <= 1 / 30 + 0.005 + 1e-9
    assert delta.t_s[-1] - delta.t_s[0] <= 10.0


def test_a_client_gets_only_new_rows_then_a_gap_when_it_fell_behind():
    table = DisplayTable(('a', 'b'), window_s=1.0, display_hz=10.0)
    cursor = ClientCursor()
    for k in range(5):
        table.add(k * 0.1, [k, float('nan')])
    first = table.since(cursor.index, cursor.generation)
    assert first.reset and len(first.t_s) == 5 and first.columns['b'] == (None,) * 5
    cursor.generation, cursor.index = table.generation, first.next_index
    table.add(0.5, [5, 1])
    second = table.since(cursor.index, cursor.generation)
    assert second.t_s == (0.5,) and second.columns['a'] == (5.0,) and not second.gap
    cursor.index = second.next_index
    for k in range(6, 40):       # far more than the ring holds (1 s at 10 Hz + headroom)
        table.add(k * 0.1, [k, 0])
    late = table.since(cursor.index, cursor.generation)
    assert late.gap and not late.reset
    assert late.t_s[-1] == pytest.approx(3.9) and late.t_s[-1] - late.t_s[0] <= 1.0 + 1e-9


def test_time_going_back_restarts_the_table():
    table = DisplayTable(('a',), window_s=5.0, display_hz=10.0)
    for k in range(30):
        table.add(100.0 + k * 0.1, [k])
    generation = table.generation
    table.add(0.0, [0])        # a new sim run: sim time starts again
    assert table.generation == generation + 1
    delta = table.since(table.ring.total, generation)
    assert delta.reset and delta.t_s == (0.0,)
    assert not table.add(float('nan'), [1])


def test_min_max_decimation_keeps_the_peaks_a_stride_would_drop():
    t = np.linspace(0, 10, 10001)
    v = np.sin(t)
    v[5003] = 5.0   # one spike
    td, vd = min_max_decimate(t, v, 200)
    assert len(td) <= 200 and 5.0 in vd and vd.min() == pytest.approx(v.min())
    assert np.all(np.diff(td) > 0)
    assert len(min_max_decimate(t[:10], v[:10], 200)[0]) == 10
    with pytest.raises(RingBufferError):
        min_max_decimate(t, v, 1)


def test_alarms_from_diagnostics_keep_their_time_and_clear():
    model = AlarmModel()
    estop = DiagnosticSample('actuation: emergency stop', 2, 'latched',
                             (('condition', 'emergency_stop'), ('detail', 'button')))
    model.update(10.0, [estop,
                        DiagnosticSample('sensors: pa1', 1, 'stale: not answering',
                                         (('condition', 'stale'),)),
                        DiagnosticSample('controller', 0, 'fh_sdre')])
    assert [(a.category, a.since_s) for a in model.active] == [('e-stop', 10.0),
                                                             ('stale sensor', 10.0)]
    model.update(11.0, [estop])
    assert model.active[0].since_s == 10.0          # same alarm, same since
    model.update(12.0, [DiagnosticSample('actuation: emergency stop', 0, 'released')])
    assert [a.category for a in model.active] == ['stale sensor']
    assert model.history[0].cleared_s == 12.0 and model.history[0].since_s == 10.0
    # by the condition key, never the words of the message
    assert categorize('actuation: ta3', (('condition', 'interlock'),)) == 'interlock'
    assert categorize('actuation: pa1', (('condition', 'watchdog'),)) == 'watchdog'
    assert categorize('recorder: lost messages', (('condition', 'ok'),)) == 'recorder'
    assert categorize('controller: pa1 health', (('condition', 'health'),)) == 'health'
    assert categorize('sim', ()) == 'health'


def test_console_raises_its_own_stale_alarm_for_a_silent_channel():
    model = AlarmModel(stale_after_s=0.5)
    model.check_stale(1.0, {'pa1': 0.9, 'pa2': None})
    assert model.active == []                      # pa2 never heard: absent, not an alarm
    model.check_stale(2.0, {'pa1': 0.9, 'pa2': None})
    assert [a.name for a in model.active] == ['console: pa1 displacement']
    model.check_stale(2.1, {'pa1': 2.05, 'pa2': None})
    assert model.active == []


def test_a_recorder_gone_silent_is_an_alarm_until_heard_again():
    # a SIGKILLed recorder cannot report; the console notices its status missing
    model = AlarmModel()
    model.check_recorder(5.0, None)                # never heard: no recorder in this graph
    assert model.active == []
    model.check_recorder(5.0, 2.5)
    assert model.active == []
    model.check_recorder(5.6, 2.5)                 # 3.1 s silent: three publications missed
    assert [(a.name, a.category, a.level) for a in model.active] == [
        ('console: recorder', 'recorder', 2)]
    assert model.active[0].message.startswith('not recording')
    model.check_recorder(6.0, 5.9)                 # heard again (the recorder started again)
    assert model.active == []


def test_allow_list_maps_each_action_to_one_call_and_never_sets_actuation():
    assert {a.action_id for a in ALLOW_LIST} == {
        'wave_start', 'wave_stop', 'wave_restart', 'controller', 'health_reset', 'record_start',
        'record_stop', 'record_acknowledge', 'estop', 'estop_release'}
    for action in ALLOW_LIST:
        if isinstance(action, ParameterSet):
            assert action.node != 'actuation'
    assert resolve('estop') == ServiceCall('estop', 'emergency stop', 'actuation',
                                           'emergency_stop', 'std_srvs/srv/SetBool', True)
    chosen = resolve('controller', 'pd')
    assert isinstance(chosen, ParameterSet) and chosen.value == 'pd'
    for bad, value, fragment in (('publish_pressure', None, 'not an allowed action'),
                                 (3, None, 'must be a string'),
                                 ('controller', 'pd; rm -rf', 'identifier'),
                                 ('controller', 5, 'identifier'),
                                 ('estop', True, 'takes no value')):
        with pytest.raises(ActionRefused, match=fragment):
            resolve(bad, value)
    with pytest.raises(AllowListError, match='never sets an actuation parameter'):
        check_allow_list((ParameterSet('vent', 'vent', 'actuation', 'command_timeout_s'),))
    with pytest.raises(AllowListError, match='twice'):
        check_allow_list(ALLOW_LIST + ALLOW_LIST[:1])


def test_console_model_samples_reference_and_measured_together():
    model = ConsoleModel(RIG, window_s=5.0, display_hz=10.0)
    cursor = ClientCursor()
    for k in range(100):                             # 1 s at 100 Hz
        t = 50.0 + k * 0.01
        model.on_time(t, sim_time=True)
        model.on_displacement('pa1', t, 0.006 + 0.001 * math.sin(t), t)
        model.on_reference(t, ['pa1', 'pa2'], [0.006, 0.007])
        model.on_command('pa1', 20e3, pressure=True)
        model.on_command('pa1', float('nan'), pressure=False)
        model.display_tick(t)
    frame = model.frame(cursor)
    assert 9 <= len(frame['t']) <= 11
    assert frame['lines']['pa2/measured'] == (None,) * len(frame['t'])   # never heard
    assert frame['lines']['pa2/reference'][0] == pytest.approx(0.007)
    summary = frame['summary']
    assert summary['time']['source'] == 'sim time'
    assert summary['bars'][0] == {'channel': 'pa1', 'pressure_pa': 20e3, 'vacuum_pa': 0.0}
    assert model.frame(cursor)['t'] == ()            # nothing new for this client
    model.on_diagnostics(51.0, [DiagnosticSample('controller', 0, 'pd (measurements)',
                                                 (('controller', 'pd'),)),
                                DiagnosticSample('recorder', 0, 'paused', (('bag', '/b'),))])
    summary = model.summary()
    assert summary['controller']['active'] == 'pd'
    assert summary['recording'] == {'state': 'paused', 'bag': '/b', 'messages': ''}


def test_contact_force_has_its_own_line_in_newtons():
    model = ConsoleModel(RIG, window_s=5.0, display_hz=10.0)
    cursor = ClientCursor()
    for k in range(50):
        t = 10.0 + k * 0.01
        model.on_time(t, sim_time=False)
        model.on_displacement('pa1', t, 0.007, t)
        model.on_contact_force('pa1', t, 1.25)
        model.on_contact_force('pa2', t, float('nan'))          # refused: never drawn
        model.display_tick(t)
    frame = model.frame(cursor)
    assert set(frame['lines']['pa1/contact']) == {1.25}
    assert frame['lines']['pa2/contact'] == (None,) * len(frame['t'])
    model.on_contact_force('ta9', 10.5, 3.0)                    # not a channel: ignored
    assert 'ta9/contact' not in model.latest


def test_the_run_begins_at_the_first_row_and_again_when_time_goes_back():
    model = ConsoleModel(RIG, window_s=5.0, display_hz=10.0)
    model.on_time(99.0, sim_time=True)
    model.display_tick(99.0)                         # nothing heard yet: no row, no run
    assert model.summary()['time']['run_start_s'] is None
    for k in range(30):
        t = 100.0 + k * 0.1
        model.on_time(t, sim_time=True)
        model.on_displacement('pa1', t, 0.006, t)
        model.display_tick(t)
    assert model.summary()['time'] == {'now_s': pytest.approx(102.9), 'run_start_s': 100.0,
                                       'source': 'sim time'}
    model.on_time(3.0, sim_time=True)                # a new sim run
    assert model.summary()['time']['run_start_s'] is None
    model.on_displacement('pa1', 3.0, 0.006, 3.0)
    model.display_tick(3.0)
    assert model.summary()['time']['run_start_s'] == 3.0
