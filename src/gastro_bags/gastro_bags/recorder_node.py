"""The ``recorder`` node: records the gastro graph to a rosbag2 bag (MCAP or sqlite3) that
survives a SIGKILL of the recorder (see :mod:`gastro_bags.split_writer` for the flush policy).

Thin shell: it discovers topics, matches each publisher's QoS, hands raw CDR bytes
(``raw=True``) to :class:`~gastro_bags.split_writer.SplitBagWriter` and rotates splits on a steady
timer (wall time: the loss bound is about wall time, whatever the graph's clock does).

Recorded subscriptions are polled, not waited on: they sit in a callback group the executor never
runs (:class:`PolledGroup`), so DDS queues their samples (``SUBSCRIPTION_DEPTH`` each) and a
steady timer takes everything queued every ``poll_period_s``. Waking for each message cost one
executor round (a wait-set rebuild over every entity) per message, which on 2 cores made the
recorder the largest CPU user of a 200 Hz graph and slowed the lockstep loop it records to half
speed.
Receive stamps: on wall time the middleware's own receive time of each sample (what rosbag2
records); on sim time the node clock when the sample is taken (sim time, at most one poll late).
On sim time nothing is stamped before the clock has started (the first non-zero /clock): what
is taken before is held, bounded, and written stamped with the first /clock time (see
:mod:`gastro_bags.bag_time`; the run info's ``bag_time`` says how many).

Parameters: :data:`PARAMETERS`, all fixed for the duration of a recording (the package README's
table is generated from it). ``~/record`` (std_srvs/SetBool) pauses (false) and resumes (true)
writing into the same bag; what arrives while paused is taken and dropped. The run metadata
parameters (controller .. run_info) are stored in the bag (see :mod:`gastro_bags.run_info`).
"""

from __future__ import annotations

import importlib
import shutil
import sys
from dataclasses import replace
from datetime import datetime, timezone
from itertools import repeat
from pathlib import Path
from typing import Any

import yaml
from rcl_interfaces.msg import ParameterEvent, SetParametersResult
from rcl_interfaces.srv import GetParameters
from rclpy.callback_groups import CallbackGroup
from rclpy.clock import Clock, ClockType
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.exceptions import InvalidHandle
from rclpy.node import Node
from rclpy.parameter import Parameter, parameter_value_to_python
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    QoSProfile,
    ReliabilityPolicy,
    qos_profile_parameter_events,
)
from rosbags.interfaces import (
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)
from std_srvs.srv import SetBool, Trigger

from gastro_bags.bag_time import PreClockHold, bag_time_rule
from gastro_bags.loss import LOST_MESSAGES_KEY, LossCounter
from gastro_bags.run_info import (
    CUSTOM_DATA_KEY,
    RUN_INFO_TOPIC,
    RUN_INFO_TYPE,
    SENSOR_CHAIN_PARAMETERS,
    RunInfo,
    RunInfoError,
    git_revision,
    parse_key_values,
    sensor_chain_from_parameters,
    sensor_chain_not_recorded,
)
from gastro_bags.split_writer import STORAGE_FORMATS, BagWriteError, SplitBagWriter, TopicSpec
from gastro_bags.typesupport import jazzy_typestore, knows_type
from gastro_description.diagnostics import DETAIL_KEY, Condition, Level, Status
from gastro_description.rig import RigDescriptionError, load_rig
from gastro_ros.diagnostics import DiagnosticsReporter
from gastro_ros.parameters import ParameterSpec, declare_parameters
from gastro_ros.qos import COMMAND_QOS, DIAGNOSTICS_QOS, REFERENCE_QOS, SENSOR_QOS, STATE_QOS
from gastro_ros.rclpy_private import RCLError, take_messages, take_messages_lost
from gastro_ros.spin import NodeStartupError, spin_node
from gastro_ros.stamps import ns_to_sec_nanosec
from gastro_ros.topics import (
    displacement_topic,
    pressure_cmd_topic,
    raw_counts_topic,
    vacuum_cmd_topic,
)

__all__ = ['PARAMETERS', 'PolledGroup', 'RecorderNode', 'free_space_problem', 'main',
           'qos_to_rosbags', 'restart_bag_path', 'subscription_qos']

GLOBAL_TOPICS = ('/diagnostics', '/clock')
NEVER_DISCOVERED = ('/rosout', '/parameter_events')
#: each recorded topic's queue (keep-last): what the recorder may fall behind by, per topic,
#: before the middleware drops the oldest; 5 s of a 2 kHz topic (a sensor stream beside the
#: graph), 50 s of a 200 Hz one. Memory is taken only while samples wait.
SUBSCRIPTION_DEPTH = 10000
#: messages taken per poll before timers and services get a turn again
DRAIN_LIMIT = 20000
#: messages of one topic taken in one run before the next topic's turn
RUN_LIMIT = 2000
#: the log line's first word once the graph's topics are subscribed (scripts/launch.sh --ready)
READY_MARK = 'ready'
#: after a failure to write, the first wait before a new bag, doubled per failure in a row
RETRY_FIRST_S = 1.0
RETRY_MAX_S = 60.0


def contract_topics(channels: tuple[str, ...]) -> dict[str, tuple[str, QoSProfile]]:
    """The graph's topics (relative to its namespace; DESIGN.md's topic contract) with their
    types and the QoS their publishers use: what the recorder subscribes at start."""
    topics: dict[str, tuple[str, QoSProfile]] = {}
    for channel in channels:
        topics[displacement_topic(channel)] = ('sensor_msgs/msg/Range', SENSOR_QOS)
        topics[raw_counts_topic(channel)] = ('std_msgs/msg/UInt16', SENSOR_QOS)
        topics[pressure_cmd_topic(channel)] = ('sensor_msgs/msg/FluidPressure', COMMAND_QOS)
        topics[vacuum_cmd_topic(channel)] = ('sensor_msgs/msg/FluidPressure', COMMAND_QOS)
    topics['control/state'] = ('sensor_msgs/msg/JointState', STATE_QOS)
    topics['reference'] = ('trajectory_msgs/msg/JointTrajectory', REFERENCE_QOS)
    topics['/diagnostics'] = ('diagnostic_msgs/msg/DiagnosticArray', DIAGNOSTICS_QOS)
    return topics

#: every parameter of the node, declared once (README table generated from it); all fixed for
#: the duration of a recording
PARAMETERS: tuple[ParameterSpec, ...] = (
    ParameterSpec('output', '', 'bag directory; empty: rosbag2_gastro_<UTC date-time> in the '
                  'working directory', read_only=True),
    ParameterSpec('storage', 'mcap', 'bag storage', choices=STORAGE_FORMATS, read_only=True),
    ParameterSpec('compression', 'none', "'zstd' compresses each MCAP chunk (still plain .mcap "
                  'files)', choices=('none', 'zstd'), read_only=True),
    ParameterSpec('split_duration_s', 1.0, 'wall seconds per split: at most this much is lost '
                  'on SIGKILL', '0.05 .. 60', low=0.05, high=60.0, read_only=True),
    ParameterSpec('topics', [], 'topics to record besides discovery (relative names resolve '
                  'in the namespace)', array_type=Parameter.Type.STRING_ARRAY, read_only=True),
    ParameterSpec('discover', True, 'also record everything under the namespace, /diagnostics '
                  'and /clock', read_only=True),
    ParameterSpec('exclude', [], 'topics never recorded', array_type=Parameter.Type.STRING_ARRAY,
                  read_only=True),
    ParameterSpec('discovery_period_s', 0.5, 'wall seconds between looks for new topics',
                  '0.05 .. 60', low=0.05, high=60.0, read_only=True),
    ParameterSpec('poll_period_s', 0.01, 'wall seconds between takes of the queued samples',
                  '0.001 .. 0.5', low=0.001, high=0.5, read_only=True),
    ParameterSpec('gap_s', 1.0, 'a topic silent longer than this and then back is marked as a '
                  'gap (metadata gastro.lost_messages)', '0.01 .. 3600', low=0.01, high=3600.0,
                  read_only=True),
    ParameterSpec('min_free_space_mb', 20.0, 'refuse to start, or stop writing cleanly (see '
                  'restart_on_failure), below this much free disk (MiB)', '0 .. 1e9', low=0.0,
                  high=1e9, read_only=True),
    ParameterSpec('record', True, 'record from the start; ~/record (std_srvs/SetBool) pauses '
                  'and resumes', read_only=True),
    ParameterSpec('restart_on_failure', True, 'after a failure to write (full disk, I/O error), '
                  'or when scripts/launch.sh restarts a recorder that died: record again into '
                  'a new bag (<output>-2, -3, ...), retrying with backoff (1 s doubling to '
                  '60 s); false: a failure ends the recorder (exit 1), and restarted by '
                  'launch.sh it only reports "not recording" until ~/record true',
                  read_only=True),
    ParameterSpec('interrupted', '', 'set by scripts/launch.sh when it restarts a recorder that '
                  'died: what ended it (raised on /diagnostics until ~/acknowledge)',
                  read_only=True),
    ParameterSpec('previous_bag', '', 'set by scripts/launch.sh with interrupted: the bag the '
                  'recorder that died was writing', read_only=True),
    ParameterSpec('controller', '', 'run metadata: controller', read_only=True),
    ParameterSpec('preset', '', 'run metadata: preset / experiment', read_only=True),
    ParameterSpec('reference', '', 'run metadata: reference shape', read_only=True),
    ParameterSpec('seed', -1, 'run metadata: random seed (-1: none)', '>= -1', low=-1,
                  high=2 ** 62, read_only=True),
    ParameterSpec('git_revision', '', 'run metadata: code revision (empty: of the working '
                  'directory)', read_only=True),
    ParameterSpec('parameters_file', '', "run metadata: a YAML file embedded as the run's "
                  'parameters', read_only=True),
    ParameterSpec('run_info', [], "run metadata: 'key=value' entries",
                  array_type=Parameter.Type.STRING_ARRAY, read_only=True),
    ParameterSpec('sensors_node', 'sensors', "run metadata: the sensors node whose filter and "
                  "rate parameters go into the run info's sensor_chain (relative names resolve "
                  'in the namespace)', read_only=True),
)


def qos_to_rosbags(profile: QoSProfile) -> Qos:
    """An rclpy QoS profile as rosbags writes it in metadata.yaml (same enum numbering)."""
    def duration(value: Any) -> QosTime:
        nanoseconds = int(getattr(value, 'nanoseconds', 0))
        return QosTime(*ns_to_sec_nanosec(nanoseconds))
    return Qos(
        history=QosHistory(int(profile.history)), depth=int(profile.depth),
        reliability=QosReliability(int(profile.reliability)),
        durability=QosDurability(int(profile.durability)),
        deadline=duration(profile.deadline), lifespan=duration(profile.lifespan),
        liveliness=QosLiveliness(int(profile.liveliness)),
        liveliness_lease_duration=duration(profile.liveliness_lease_duration),
        avoid_ros_namespace_conventions=bool(profile.avoid_ros_namespace_conventions))


def subscription_qos(offered: list[QoSProfile]) -> QoSProfile:
    """What rosbag2 does: reliable only if every publisher is, transient-local likewise."""
    reliable = bool(offered) and all(
        p.reliability == ReliabilityPolicy.RELIABLE for p in offered)
    latched = bool(offered) and all(
        p.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in offered)
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=SUBSCRIPTION_DEPTH,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


class PolledGroup(CallbackGroup):
    """A callback group the executor never runs: its entities stay out of every wait set.

    rclpy's executor adds an entity to its wait set only when ``callback_group.can_execute``
    says so; the recorder takes these subscriptions' samples itself, on its poll timer.
    """

    def can_execute(self, entity: object) -> bool:
        return False

    def beginning_execution(self, entity: object) -> bool:
        return False

    def ending_execution(self, entity: object) -> None:
        pass


def _message_class(msgtype: str) -> type | None:
    package, _, name = msgtype.partition('/msg/')
    try:
        return getattr(importlib.import_module(f'{package}.msg'), name)
    except (ImportError, AttributeError, ValueError):
        return None


class RecorderNode(Node):
    """Records the graph; ``failure`` receives the reason of every failure to record.

    A failure to write (full disk, I/O error) closes what it can of the bag (the closed splits
    stay readable) and reports ``not recording``; with ``restart_on_failure`` the node records
    again into a new bag after a backoff, without it the node ends. scripts/launch.sh starts a
    recorder process that ended again, with ``interrupted`` saying why: it records into a new
    bag, or (``restart_on_failure`` false) only reports ``not recording`` until ~/record true.
    Either way the interruption is an ERROR on /diagnostics until ~/acknowledge.
    """

    def __init__(self, *, failure: list[str] | None = None) -> None:
        super().__init__('recorder')
        self._failure = failure if failure is not None else []
        self._declare_parameters()
        self._typestore = jazzy_typestore()
        self._recorded: dict[str, Any] = {}
        self._types: dict[str, str] = {}  # each recorded topic's type (a new bag adds them)
        self._ignored: set[str] = set()
        self._message_count = 0
        self._paused = not self._record_at_start
        self._writer: SplitBagWriter | None = None
        self._last_bag = ''
        # why nothing is written (a failure, or a restart without restart_on_failure); None
        # while recording or paused
        self._not_recording: str | None = None
        self._not_recorded_messages = 0  # taken and dropped since recording stopped
        # an interruption the operator has not acknowledged yet (~/acknowledge)
        self._interruption: dict[str, str] | None = None
        # what the next bag continues (its run info's continues_from), acknowledged or not
        self._continues: dict[str, str] | None = None
        self._failures_in_a_row = 0
        self._retry_timer: Any = None
        self._retry_delay_s = 0.0
        # lost samples per topic (gastro_bags.loss): sequence gaps + message-lost events
        self._loss = LossCounter(gap_s=self._gap_s)
        self._lost_reported = 0
        self._gaps_reported = 0
        # on sim time, what arrives before the clock has started waits here (bag_time)
        self._pre_clock = PreClockHold()
        self._clock_started = not self._on_sim_time()
        self._run_info_value = self._run_info()
        self._diagnostics = DiagnosticsReporter(self)
        self._steady = steady = Clock(clock_type=ClockType.STEADY_TIME)
        if self._interrupted:
            # started again by scripts/launch.sh after the recorder process died
            self._interruption = {'reason': self._interrupted, 'since': _utc_now(),
                                  'previous_bag': self._previous_bag, 'resumed_at': '',
                                  'bag': ''}
            self._continues = {'previous_bag': self._previous_bag, 'reason': self._interrupted,
                               'stopped_at': self._interruption['since']}
            self.get_logger().error(f'the previous recorder was interrupted: {self._interrupted}'
                                    f' (bag {self._previous_bag or "unknown"})')
        if self._interrupted and not self._restart_on_failure:
            self._not_recording = (f'the previous recorder was interrupted '
                                   f'({self._interrupted}); restart_on_failure is false')
        else:
            try:
                self._open_bag(restart_bag_path(self._output) if self._interrupted
                               else Path(self._output))
            except BagWriteError as exc:
                if not self._interrupted:
                    raise NodeStartupError(str(exc)) from None
                self._fail(str(exc))
        self._split_timer = self.create_timer(self._split_duration_s, self._rotate, clock=steady)
        self._polled = PolledGroup()
        self._poll_timer = self.create_timer(self._poll_period_s, self._drain, clock=steady)
        self._discovery_timer = self.create_timer(
            self._discovery_period_s, self._discover, clock=steady)
        self.add_on_set_parameters_callback(self._refuse_changes)
        self.create_service(SetBool, '~/record', self._on_record)
        self.create_service(Trigger, '~/acknowledge', self._on_acknowledge)
        # the graph's own topics are subscribed before anything is published on them
        self._expected: dict[str, str] = {}  # subscribed ahead, not yet seen published: type
        self._watch_sensors_node()
        self._subscribe_contract()
        self._discover()
        self._report()
        if self._writer is not None:
            self.get_logger().info(
                f'recording to {self._writer.path} ({self._storage}, '
                f'{self._split_duration_s:g} s splits)')
        # what the graph scripts wait for before starting the other nodes (launch.sh --ready)
        self.get_logger().info(
            f'{READY_MARK}: subscribed to {len(self._recorded)} topics of the graph ahead of '
            'their publishers; others are recorded once discovered')

    # ------------------------------------------------------------------ parameters
    def _declare_parameters(self) -> None:
        values = declare_parameters(self, PARAMETERS)
        self._output = str(values['output'])
        self._storage = str(values['storage'])
        self._compression = str(values['compression'])
        self._split_duration_s = float(values['split_duration_s'])
        self._topics = [str(topic) for topic in values['topics']]
        self._discover_all = bool(values['discover'])
        self._exclude = [str(topic) for topic in values['exclude']]
        self._discovery_period_s = float(values['discovery_period_s'])
        self._poll_period_s = float(values['poll_period_s'])
        self._gap_s = float(values['gap_s'])
        self._min_free_mb = float(values['min_free_space_mb'])
        self._controller = str(values['controller'])
        self._preset = str(values['preset'])
        self._reference = str(values['reference'])
        self._seed = int(values['seed'])
        self._git_revision = str(values['git_revision'])
        self._parameters_file = str(values['parameters_file'])
        self._extra = [str(item) for item in values['run_info']]
        self._record_at_start = bool(values['record'])
        self._sensors_node = str(values['sensors_node'])
        self._restart_on_failure = bool(values['restart_on_failure'])
        self._interrupted = str(values['interrupted'])
        self._previous_bag = str(values['previous_bag'])
        if self._compression == 'zstd' and self._storage != 'mcap':
            raise NodeStartupError("parameter compression: 'zstd' needs storage 'mcap', got "
                                   f'{self._storage!r}')
        if not self._output:
            now = Clock(clock_type=ClockType.SYSTEM_TIME).now().nanoseconds
            stamp = datetime.fromtimestamp(now * 1e-9, timezone.utc)
            self._output = f'rosbag2_gastro_{stamp:%Y_%m_%d-%H_%M_%S}'

    def _refuse_changes(self, parameters: list[Parameter]) -> SetParametersResult:
        fixed = [p.name for p in parameters if p.name != 'use_sim_time']
        if fixed:
            return SetParametersResult(
                successful=False,
                reason=f'{", ".join(fixed)}: fixed while recording; restart the recorder to '
                       'record with other settings')
        return SetParametersResult(successful=True)

    def _run_info(self) -> RunInfo:
        try:
            extra = parse_key_values(self._extra)
        except RunInfoError as exc:
            raise NodeStartupError(f"parameter 'run_info': {exc}") from None
        parameters: dict[str, Any] = {}
        if self._parameters_file:
            try:
                loaded = yaml.safe_load(Path(self._parameters_file).read_text(encoding='utf-8'))
            except OSError as exc:
                raise NodeStartupError(
                    f"parameter 'parameters_file': cannot read {self._parameters_file} "
                    f'({exc.strerror})') from None
            except yaml.YAMLError:
                raise NodeStartupError(
                    f"parameter 'parameters_file': {self._parameters_file} is not YAML") from None
            parameters = loaded if isinstance(loaded, dict) else {'value': loaded}
        now = Clock(clock_type=ClockType.SYSTEM_TIME).now().nanoseconds
        sim_time = self._on_sim_time()
        return RunInfo(
            controller=self._controller, preset=self._preset, reference=self._reference,
            seed=None if self._seed < 0 else self._seed,
            git_revision=self._git_revision or git_revision(),
            started_at=datetime.fromtimestamp(now * 1e-9, timezone.utc).isoformat(),
            parameters=parameters, extra=extra,
            bag_time={'clock': 'sim' if sim_time else 'wall',
                      'rule': bag_time_rule(sim_time=sim_time)},
            sensor_chain=sensor_chain_not_recorded(
                f'no sensors node {self._sensors_fqn} seen while recording'))

    @property
    def _sensors_fqn(self) -> str:
        name = self._sensors_node
        if name.startswith('/'):
            return name
        return f'{self.get_namespace().rstrip("/")}/{name}'

    # ------------------------------------------------------------------ sensor chain
    def _watch_sensors_node(self) -> None:
        """The sensors node's filter and rate into the run info: read over its parameter
        service once it appears; later changes from /parameter_events."""
        self._sensor_chain_known = False
        self._sensor_request: Any = None
        self._sensor_client = self.create_client(
            GetParameters, f'{self._sensors_fqn}/get_parameters')
        self.create_subscription(ParameterEvent, '/parameter_events', self._on_parameter_event,
                                 qos_profile_parameter_events)

    def _look_for_sensors_node(self) -> None:
        if self._sensor_chain_known or self._sensor_request is not None:
            return
        fqns = {f'{namespace.rstrip("/")}/{name}'
                for name, namespace in self.get_node_names_and_namespaces()}
        if self._sensors_fqn not in fqns or not self._sensor_client.service_is_ready():
            return
        request = GetParameters.Request(names=list(SENSOR_CHAIN_PARAMETERS.values()))
        self._sensor_request = self._sensor_client.call_async(request)
        self._sensor_request.add_done_callback(self._on_sensor_parameters)

    def _on_sensor_parameters(self, future: Any) -> None:
        self._sensor_request = None
        try:
            response = future.result()
        except Exception as exc:  # the service went away mid-call: try again next look
            self.get_logger().warning(f'sensor chain not read from {self._sensors_fqn}: {exc}')
            return
        if response is None:
            return
        names = list(SENSOR_CHAIN_PARAMETERS.values())
        values = {name: (parameter_value_to_python(value) if value.type else None)
                  for name, value in zip(names, response.values)}
        self._sensor_chain_known = True
        chain = sensor_chain_from_parameters(self._sensors_fqn, values)
        self.get_logger().info(f'sensor chain from {self._sensors_fqn}: {values}')
        self._update_run_info(sensor_chain=chain)

    def _on_parameter_event(self, event: ParameterEvent) -> None:
        if not self._sensor_chain_known or event.node != self._sensors_fqn:
            return
        watched = set(SENSOR_CHAIN_PARAMETERS.values())
        changed = [p for p in (*event.new_parameters, *event.changed_parameters)
                   if p.name in watched]
        if not changed:
            return
        chain = dict(self._run_info_value.sensor_chain)
        stamp_ns = self.get_clock().now().nanoseconds
        chain['changes'] = [*chain.get('changes', []), *(
            {'stamp_ns': stamp_ns, 'name': p.name,
             'value': parameter_value_to_python(p.value)} for p in changed)]
        self.get_logger().warning(
            f'sensor chain changed while recording: '
            f'{ {p.name: parameter_value_to_python(p.value) for p in changed} }')
        self._update_run_info(sensor_chain=chain)

    def _on_sim_time(self) -> bool:
        return self.get_clock().ros_time_is_active

    def _open_bag(self, path: Path) -> None:
        """A new bag (at start, or recording again after an interruption): the run info first,
        each topic added as its next message arrives."""
        run_info = self._run_info_value
        if self._continues is not None:
            run_info = replace(run_info, continues_from={
                **self._continues,
                'messages_not_recorded': (None if self._interrupted and not self._last_bag
                                          else self._not_recorded_messages)})
        self._run_info_value = run_info
        writer = SplitBagWriter(
            path, typestore=self._typestore, storage=self._storage,
            custom_data={CUSTOM_DATA_KEY: run_info.to_json()},
            min_free_bytes=int(self._min_free_mb * 2 ** 20),
            compress=self._compression == 'zstd')
        self._writer = writer
        self._continues = None
        self._last_bag = str(writer.path)
        self._message_count = 0
        self._loss = LossCounter(gap_s=self._gap_s)
        self._lost_reported = self._gaps_reported = 0
        try:
            if self._clock_started:
                self._write_run_info(self.get_clock().now().nanoseconds)
            else:
                self._add_run_info_topic()
        except BagWriteError:
            self._writer = None
            writer.close()
            raise

    def _add_run_info_topic(self) -> str:
        topic = self.resolve_topic_name(RUN_INFO_TOPIC)
        assert self._writer is not None
        if topic not in self._writer.topics_added:
            self._writer.add_topic(TopicSpec(topic, RUN_INFO_TYPE))
        self._ignored.add(topic)
        return topic

    def _write_run_info(self, stamp_ns: int) -> None:
        """The run info as a message (and in metadata.yaml): at start, and again whenever the
        recorder learns more (the last one is complete)."""
        topic = self._add_run_info_topic()
        assert self._writer is not None
        text = self._run_info_value.to_json()
        self._writer.set_custom_data(CUSTOM_DATA_KEY, text)
        message = self._typestore.types['std_msgs/msg/String'](data=text)
        data = self._typestore.serialize_cdr(message, RUN_INFO_TYPE)
        self._writer.write(topic, stamp_ns, data)

    def _update_run_info(self, **changes: Any) -> None:
        """New sections of the run info: into metadata.yaml now, and as a run_info message once
        the clock has started (before that, the first message carries them)."""
        self._run_info_value = replace(self._run_info_value, **changes)
        if self._writer is None or self._not_recording is not None:
            return  # the next bag starts with it
        self._writer.set_custom_data(CUSTOM_DATA_KEY, self._run_info_value.to_json())
        if self._clock_started:
            try:
                self._write_run_info(self.get_clock().now().nanoseconds)
            except BagWriteError as exc:
                self._fail(str(exc))

    def _start_clock(self, now_ns: int) -> bool:
        """Sim time has started: the run info first, then everything held, stamped ``now_ns``;
        False once recording has stopped."""
        assert self._writer is not None
        self._clock_started = True
        held = self._pre_clock.release(now_ns)
        self._run_info_value = replace(
            self._run_info_value,
            bag_time={**self._run_info_value.bag_time, **self._pre_clock.summary()})
        try:
            self._write_run_info(now_ns)
            for topic, data in held:
                self._writer.write(topic, now_ns, data)
        except BagWriteError as exc:
            self._fail(str(exc))
            return False
        self._message_count += len(held)
        self.get_logger().info(
            f'clock started at {now_ns * 1e-9:.3f} s: {len(held)} message(s) taken before it '
            f'written at that time, {self._pre_clock.dropped_total} dropped')
        return True

    # ------------------------------------------------------------------ recording
    def _wanted(self, topic: str) -> bool:
        if topic in self._exclude_resolved or topic in self._ignored:
            return False
        if topic in self._explicit:
            return True
        if not self._discover_all or any(part.startswith('_') for part in topic.split('/')):
            return False
        if topic in GLOBAL_TOPICS:
            return True
        if topic in NEVER_DISCOVERED:
            return False
        namespace = self.get_namespace().rstrip('/')
        return topic.startswith(namespace + '/')

    @property
    def _explicit(self) -> set[str]:
        return {self.resolve_topic_name(name) for name in self._topics}

    @property
    def _exclude_resolved(self) -> set[str]:
        return {self.resolve_topic_name(name) for name in self._exclude}

    def _subscribe_contract(self) -> None:
        """Subscribe the graph's own topics (the installed rig's channels) at start, with the
        QoS their publishers use, so that nothing they publish is lost to the recorder's
        discovery period. Each enters the bag when it is first seen published (with the QoS
        offered then); one never published is never in the bag."""
        if not self._discover_all:
            return
        try:
            channels = load_rig().channel_names
        except RigDescriptionError as exc:
            self.get_logger().warning(f'graph topics not subscribed ahead: {exc}')
            return
        for name, (msgtype, qos) in contract_topics(channels).items():
            topic = self.resolve_topic_name(name)
            message_class = _message_class(msgtype)
            if not self._wanted(topic) or message_class is None:
                continue
            self._recorded[topic] = self._subscribe(message_class, topic, QoSProfile(
                history=HistoryPolicy.KEEP_LAST, depth=SUBSCRIPTION_DEPTH,
                reliability=qos.reliability, durability=DurabilityPolicy.VOLATILE))
            self._expected[topic] = msgtype
            self._types[topic] = msgtype

    def _subscribe(self, message_class: type, topic: str, qos: QoSProfile) -> Any:
        return self.create_subscription(
            message_class, topic, _never_called, qos, raw=True,
            callback_group=self._polled, event_callbacks=SubscriptionEventCallbacks(
                message_lost=_never_called, use_default_callbacks=False))

    def _discover(self) -> None:
        self._look_for_sensors_node()
        for topic, types in self.get_topic_names_and_types():
            if topic in self._expected:
                self._confirm(topic, types)
                continue
            if topic in self._recorded or not self._wanted(topic):
                continue
            if len(types) != 1:
                self._ignore(topic, f'has several types {types}')
                continue
            msgtype = types[0]
            offered = [info.qos_profile for info in self.get_publishers_info_by_topic(topic)]
            if not offered:
                continue  # only subscribers so far: its QoS is not known yet
            message_class = _message_class(msgtype)
            if message_class is None or not knows_type(self._typestore, msgtype):
                self._ignore(topic, f'type {msgtype} is not installed or has no definition')
                continue
            if not self._add_to_bag(topic, msgtype, offered):
                return
            self._recorded[topic] = self._subscribe(
                message_class, topic, subscription_qos(offered))
            self._types[topic] = msgtype
            self._loss.set_publisher_count(topic, len(offered))
            self.get_logger().info(f'recording {topic} ({msgtype})')

    def _add_to_bag(self, topic: str, msgtype: str, offered: list[QoSProfile]) -> bool:
        if self._writer is None or self._not_recording is not None:
            return True  # added to the next bag with its first message there
        try:
            self._writer.add_topic(TopicSpec(
                topic, msgtype, tuple(qos_to_rosbags(p) for p in offered)))
        except BagWriteError as exc:
            self._fail(str(exc))
            return False
        return True

    def _confirm(self, topic: str, types: list[str]) -> None:
        """A topic subscribed ahead now has publishers: into the bag with their QoS. A
        publisher of another type, or best effort where the graph's is reliable, gets the
        subscription discovery would have made."""
        offered = [info.qos_profile for info in self.get_publishers_info_by_topic(topic)]
        if not offered:
            return
        msgtype = self._expected.pop(topic)
        subscription = self._recorded[topic]
        if (types != [msgtype] or
                subscription.qos_profile.reliability != subscription_qos(offered).reliability):
            self._recorded.pop(topic)
            self._drain_topic(topic, subscription, msgtype)
            self.destroy_subscription(subscription)
            return  # the next look at the graph subscribes it as any other topic
        if self._writer is not None and topic not in self._writer.topics_added:
            if not self._add_to_bag(topic, msgtype, offered):
                return
        self._loss.set_publisher_count(topic, len(offered))
        self.get_logger().info(f'recording {topic} ({msgtype}, subscribed ahead)')

    def _drain_topic(self, topic: str, subscription: Any, msgtype: str) -> None:
        """Record what a subscription about to be replaced still holds."""
        run = take_messages(subscription, SUBSCRIPTION_DEPTH)
        if run:
            clock = self.get_clock()
            self._record_run(topic, run, clock.now().nanoseconds, clock.ros_time_is_active,
                             msgtype=msgtype)

    def _ignore(self, topic: str, reason: str) -> None:
        self._ignored.add(topic)
        self.get_logger().warning(f'not recording {topic}: {reason}')

    def _on_record(self, request: SetBool.Request, response: SetBool.Response
                   ) -> SetBool.Response:
        if self._not_recording is not None:
            if not request.data:
                response.success, response.message = False, 'not recording (see /diagnostics)'
                return response
            self._retry()  # the operator's start: now, whatever the backoff said
            response.success = self._not_recording is None
            response.message = (f'recording to {self._last_bag}' if response.success
                                else f'cannot record: {self._not_recording}')
            return response
        if request.data == (not self._paused):
            response.success = False
            response.message = f'already {"recording" if request.data else "paused"}'
        else:
            self._paused = not request.data
            response.success = True
            response.message = (f'recording to {self._last_bag}' if request.data
                                else f'paused; {self._last_bag} stays open')
            self.get_logger().info(response.message)
            self._report()
        return response

    def _drain(self) -> None:
        """Take every sample queued on the recorded topics: each topic's queue as one run, in
        order (one take call per sample, the loss count and the bag write once per run)."""
        clock = self.get_clock()
        sim_time = clock.ros_time_is_active
        now_ns = clock.now().nanoseconds
        if (sim_time and not self._clock_started and now_ns > 0
                and self._writer is not None and self._not_recording is None):
            if not self._start_clock(now_ns):
                return
        budget = DRAIN_LIMIT
        busy = True
        while busy and budget > 0:
            busy = False
            for topic, subscription in list(self._recorded.items()):
                run = take_messages(subscription, min(budget, RUN_LIMIT))
                if not run:
                    continue
                busy = True
                budget -= len(run)
                if not self._record_run(topic, run, now_ns, sim_time):
                    return

    def _record_run(self, topic: str, run: list[tuple[Any, dict]], now_ns: int,
                    sim_time: bool, *, msgtype: str | None = None) -> bool:
        """Count and write one topic's run of samples; False once recording has stopped."""
        if self._writer is None or self._not_recording is not None:
            # taken and dropped: the queues must not fill while nothing can be written
            self._not_recorded_messages += len(run)
            return True
        if topic not in self._writer.topics_added:
            # subscribed ahead, published before the graph was looked at again: into the bag
            # with the QoS offered now (its publisher is known: a sample came from it)
            offered = ([info.qos_profile for info in self.get_publishers_info_by_topic(topic)]
                       or [self._recorded[topic].qos_profile])
            if not self._add_to_bag(topic, msgtype or self._types[topic], offered):
                return False
        infos = [info for _, info in run]
        received = [int(info.get('received_timestamp') or now_ns) for info in infos]
        self._loss.observe_samples(
            topic, [info.get('publication_sequence_number') for info in infos], received)
        if self._paused:
            return True  # taken and dropped: the queue must not fill while paused
        if sim_time and not self._clock_started:
            self._pre_clock.hold(topic, [data for data, _ in run])
            return True
        stamps = repeat(now_ns) if sim_time else received
        try:
            self._message_count += self._writer.write_many(
                topic, zip(stamps, (data for data, _ in run)))
        except BagWriteError as exc:
            self._fail(str(exc))
            return False
        return True

    def _count_losses(self) -> None:
        """Poll the message-lost events (their handlers sit in the polled group, like the
        subscriptions) and the publisher counts; report what is newly lost."""
        for topic, subscription in self._recorded.items():
            self._loss.set_publisher_count(topic, subscription.get_publisher_count())
            self._loss.add_lost_events(topic, take_messages_lost(subscription))
        new_gaps = self._loss.gap_count - self._gaps_reported
        gaps = self._loss.gaps[-new_gaps:] if new_gaps > 0 else []
        self._gaps_reported = self._loss.gap_count
        if gaps:
            longest = max(gaps, key=lambda gap: gap.duration_s)
            self._say(f'gap: {len(gaps)} topic(s) silent for up to {longest.duration_s:.2f} s '
                      f'(e.g. {longest.topic}), marked in the bag metadata', warning=True)
        total = self._loss.total
        if self._writer is not None:
            self._writer.set_custom_data(LOST_MESSAGES_KEY, self._loss.to_json())
        if total != self._lost_reported:
            self._lost_reported = total
            self._say(f'{total} message(s) lost so far: {self._loss.lost_by_topic()}',
                      warning=True)

    def _rotate(self) -> None:
        if self._writer is None or self._not_recording is not None:
            self._report()
            return
        self._count_losses()
        try:
            if self._writer.rotate() is not None:
                self._failures_in_a_row = 0  # a split on disk: this bag works
            self._writer.check_free_space()
        except BagWriteError as exc:
            self._fail(str(exc))
            return
        self._report()

    def _report(self) -> None:
        lost = self._loss.total
        # stable message; the count and the topics that lost some are values
        self._diagnostics.set(
            Status.RECORDER_LOST_MESSAGES, Level.WARN if lost else Level.OK,
            'messages lost (total, per topic)' if lost else 'none lost',
            [('total', lost), ('gaps', self._loss.gap_count)]
            + list(self._loss.lost_by_topic().items()))
        self._report_interruption()
        if self._writer is None or self._not_recording is not None:
            retry = (f'in {self._retry_delay_s:g} s into a new bag'
                     if self._retry_timer is not None else
                     'off (restart_on_failure false): ~/record true starts a new bag')
            self._diagnostics.set(
                Status.RECORDER, Level.ERROR, 'not recording (detail)',
                [(DETAIL_KEY, self._not_recording or ''), ('retry', retry),
                 ('last_bag', self._last_bag),
                 ('messages_not_recorded', self._not_recorded_messages)],
                condition=Condition.NOT_RECORDING)
            return
        self._diagnostics.set(
            Status.RECORDER, Level.OK, 'paused' if self._paused else 'recording',
            [('bag', self._writer.path), ('storage', self._storage),
             ('topics', len(self._recorded)), ('messages', self._message_count),
             ('closed_splits', len(self._writer.closed_splits)),
             ('unflushed_messages', self._writer.pending_messages)]
            + ([] if self._clock_started else
               [('waiting_for_clock', 'messages held until the first non-zero /clock'),
                ('held_messages', len(self._pre_clock.held))]))

    def _report_interruption(self) -> None:
        """ERROR from an interruption until the operator acknowledges it (~/acknowledge)."""
        if self._interruption is None:
            self._diagnostics.set(Status.RECORDER_INTERRUPTION, Level.OK,
                                  'no unacknowledged interruption')
            return
        resumed = bool(self._interruption['resumed_at'])
        self._diagnostics.set(
            Status.RECORDER_INTERRUPTION, Level.ERROR,
            'recording was interrupted: acknowledge to clear' if resumed else
            'not recording: acknowledge to clear',
            [(DETAIL_KEY, self._interruption['reason']),
             ('since', self._interruption['since']),
             ('previous_bag', self._interruption['previous_bag'] or 'unknown'),
             ('resumed_at', self._interruption['resumed_at'] or 'not yet'),
             ('bag', self._interruption['bag'])],
            condition=Condition.NOT_RECORDING)

    def _fail(self, reason: str) -> None:
        """Writing failed: keep what is on disk (the closed splits), report "not recording"
        until acknowledged, and record again into a new bag after a backoff. Without
        ``restart_on_failure`` the node ends instead (exit 1; scripts/launch.sh starts it
        again, not recording, to keep reporting)."""
        if self._not_recording is not None:
            return
        self._not_recording = reason
        self._not_recorded_messages = 0
        self._failure.append(reason)
        self.get_logger().error(f'not recording: {reason}')
        if self._writer is not None:
            try:
                self._writer.close()  # a failed writer drops only its open split
            except BagWriteError:
                pass
            self._writer = None
        self._interruption = {'reason': reason, 'since': _utc_now(),
                              'previous_bag': self._last_bag, 'resumed_at': '', 'bag': ''}
        self._continues = {'previous_bag': self._last_bag, 'reason': reason,
                           'stopped_at': self._interruption['since']}
        if self._restart_on_failure:
            self._schedule_retry()
        self._report()
        if not self._restart_on_failure:
            self.context.try_shutdown()

    def _schedule_retry(self) -> None:
        self._cancel_retry()
        self._retry_delay_s = min(RETRY_MAX_S, RETRY_FIRST_S * 2 ** self._failures_in_a_row)
        self._failures_in_a_row += 1
        self._retry_timer = self.create_timer(self._retry_delay_s, self._retry,
                                              clock=self._steady)
        self.get_logger().warning(f'recording again in {self._retry_delay_s:g} s, into a new bag')

    def _cancel_retry(self) -> None:
        if self._retry_timer is not None:
            self._retry_timer.cancel()
            self.destroy_timer(self._retry_timer)
            self._retry_timer = None

    def _retry(self) -> None:
        """Record again into a new bag: the next free name after the parameter's."""
        self._cancel_retry()
        if self._not_recording is None:
            return
        path = restart_bag_path(self._output)
        problem = free_space_problem(path.parent, int(self._min_free_mb * 2 ** 20))
        try:
            if problem is not None:
                raise BagWriteError(problem)
            self._open_bag(path)
        except BagWriteError as exc:
            self.get_logger().error(f'still not recording: {exc}')
            self._not_recording = str(exc)
            if self._restart_on_failure:
                self._schedule_retry()
            self._report()
            return
        reason = self._not_recording
        self._not_recording = None
        if self._interruption is not None:  # else already acknowledged
            self._interruption.update(resumed_at=_utc_now(), bag=self._last_bag)
        self.get_logger().warning(
            f'recording again to {self._last_bag} after: {reason} '
            f'({self._not_recorded_messages} message(s) not recorded meanwhile)')
        self._report()

    def _on_acknowledge(self, request: Trigger.Request, response: Trigger.Response
                        ) -> Trigger.Response:
        if self._interruption is None:
            response.success, response.message = False, 'nothing to acknowledge'
            return response
        reason, self._interruption = self._interruption['reason'], None
        response.success, response.message = True, f'acknowledged: {reason}'
        self.get_logger().info(f'interruption acknowledged: {reason}')
        self._report()
        return response

    def close_bag(self) -> None:
        """Close the last split (clean shutdown: SIGINT, SIGTERM, end of spin)."""
        try:
            self._drain()  # what arrived since the last poll
        except (RCLError, InvalidHandle):
            pass  # the context is already gone: the queue went with it
        try:
            self._count_losses()
        except (RCLError, InvalidHandle):
            pass
        self._cancel_retry()
        writer = self._writer
        if writer is None:
            return  # not recording: the last bag was closed when writing failed
        if not self._clock_started:
            dropped = self._pre_clock.drop_held()
            self._run_info_value = replace(
                self._run_info_value,
                bag_time={**self._run_info_value.bag_time, **self._pre_clock.summary()})
            writer.set_custom_data(CUSTOM_DATA_KEY, self._run_info_value.to_json())
            self._say(f'the clock never started (no non-zero /clock): {dropped} message(s) '
                      'taken were not written (counted in the run info, bag_time)', warning=True)
        try:
            writer.close()
        except BagWriteError as exc:
            self._failure.append(str(exc))
            return
        self._say(f'closed {writer.path}: {self._message_count} messages in '
                  f'{len(writer.closed_splits)} split(s), {self._loss.total} lost')

    def _say(self, text: str, *, warning: bool = False) -> None:
        """Log, or print once the context is gone (at shutdown: logging would also try /rosout,
        whose publisher went with the context, and print "Failed to publish log message")."""
        if self.context.ok():
            # one call site per severity: rclpy refuses a second severity from the same line
            # (ValueError "Logger severity cannot be changed between calls")
            if warning:
                self.get_logger().warning(text)
            else:
                self.get_logger().info(text)
        else:
            print(f'[{"WARN" if warning else "INFO"}] [recorder]: {text}', file=sys.stderr)


def restart_bag_path(output: str | Path) -> Path:
    """Where recording goes on after an interruption: ``<output>`` if it does not exist yet,
    else the first of ``<output>-2``, ``<output>-3``, ... that does not."""
    base = Path(output)
    if not base.exists():
        return base
    number = 2
    while (candidate := base.with_name(f'{base.name}-{number}')).exists():
        number += 1
    return candidate


def free_space_problem(directory: Path, min_free_bytes: int) -> str | None:
    """Why a new bag cannot start in ``directory`` (less free space than required), or None."""
    if min_free_bytes <= 0:
        return None
    try:
        free = shutil.disk_usage(directory if str(directory) else '.').free
    except OSError as exc:
        return f'cannot look at the free space of {directory} ({exc.strerror})'
    if free < min_free_bytes:
        return (f'not enough free space for a new bag in {directory}: {free / 2 ** 20:.1f} MiB '
                f'free, min_free_space_mb is {min_free_bytes / 2 ** 20:g}')
    return None


def _utc_now() -> str:
    """Wall time now, UTC, ISO 8601 (when an interruption began or ended, for the operator)."""
    now = Clock(clock_type=ClockType.SYSTEM_TIME).now().nanoseconds
    return datetime.fromtimestamp(now * 1e-9, timezone.utc).isoformat(timespec='seconds')


def _never_called(message: object) -> None:
    """The callback of a polled subscription (its group never runs)."""


def main(args: list[str] | None = None) -> int:
    failure: list[str] = []
    code = spin_node(lambda: RecorderNode(failure=failure), args,
                     on_shutdown=lambda node: node.close_bag())
    if failure:
        print(f'error: {failure[0]}', file=sys.stderr)
        return 1
    return code


if __name__ == '__main__':
    sys.exit(main())
