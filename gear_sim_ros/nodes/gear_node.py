"""gear_node: the gear pair integrated in real time and streamed as telemetry blocks.

    ros2 run gear_sim_ros gear_node
    ros2 run gear_sim_ros gear_node --ros-args -r __ns:=/box1 --params-file config/gear_sim.yaml
    ros2 param set /gear_node ra1 3.2        # from the next sample on, state kept

Publishes gear/p, gear/velocity, gear/mesh_force, gear/backlash, the gearbox in units
(gear/dte_um, gear/mesh_force_n, gear/shaft{1,2}_angle, gear/shaft{1,2}_speed, gear/tacho),
gear/acceleration on its own grid
(std_msgs/Float64MultiArray, see gear_sim_ros/io/layout.py), /clock and /diagnostics,
and for plotting tools one stamped message per sample at plot_rate_hz: gear/plot/signals
(sensor_msgs/JointState) and gear/plot/acceleration (sensor_msgs/Imu), io/stamped.py;
and for a live view at live_view_rate_hz, scope views of the last revolution
(gear/scope/*) and the slow quantities (gear/plot/summary), nodes/live_view.py.
"""

from __future__ import annotations

import math
import sys
import time

import yaml
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64MultiArray, String

from gear_sim_ros.analysis import resample
from gear_sim_ros.errors import GearSimError
from gear_sim_ros.io.layout import (
    ACCEL2_TOPIC,
    ACCEL_TOPIC,
    CONDITION_TOPIC,
    PARAMETERS_TOPIC,
    pairs_cdr,
    split_seconds,
    stage1_topics,
    train_topics,
)
from gear_sim_ros.model.gear_pair import GearPair
from gear_sim_ros.model.integrator import Block
from gear_sim_ros.model.runner import GearboxRun
from gear_sim_ros.model.scenario import Scenario
from gear_sim_ros.model.schema import NODE_SCOPES, SCHEMA, ParamValue, Scope, resolve
from gear_sim_ros.nodes import lifecycle
from gear_sim_ros.nodes.live_view import LiveView
from gear_sim_ros.nodes.pacing import Pacer
from gear_sim_ros.nodes.plot_streams import PlotStreams
from gear_sim_ros.nodes.ros_params import coerce_integers, declare_schema, validate_update

NODE_NAME = "gear_node"
SCOPES: set[Scope] = set(NODE_SCOPES[NODE_NAME])


def telemetry_qos(publish_rate_hz: float) -> QoSProfile:
    """Reliable, two seconds of blocks deep: a reliable subscriber or recorder loses nothing."""
    return QoSProfile(reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST,
                      depth=max(10, math.ceil(2 * publish_rate_hz)),
                      durability=DurabilityPolicy.VOLATILE)


def sim_time_msg(seconds: float) -> Clock:
    msg = Clock()
    msg.clock.sec, msg.clock.nanosec = split_seconds(seconds)
    return msg


class GearNode(Node):
    """Integrates the model paced to the wall clock and publishes gap-free blocks."""

    def __init__(self, namespace: str | None = None, publish_clock: bool | None = None) -> None:
        """``namespace`` and ``publish_clock`` for a gearbox of several in one process
        (nodes/gear_fleet.py); by default the command line's (``-r __ns:=``, ``-p``)."""
        # Undeclared names reach the on-set callback, which rejects them naming the
        # parameter (rclpy's own refusal text names none).
        overrides = ([] if publish_clock is None
                     else [Parameter("publish_clock", value=publish_clock)])
        super().__init__(NODE_NAME, namespace=namespace, allow_undeclared_parameters=True,
                         parameter_overrides=overrides)
        self.values: dict[str, ParamValue] = declare_schema(
            self, [s for s in SCHEMA if s.scope in SCOPES])
        scenario = (Scenario.load(str(self.values["scenario_file"]))
                    if self.values["scenario_file"] else None)
        self._load_kernels()
        self.box = GearboxRun(dict(self.values), scenario)
        self.box.paused = not self.values["scenario_running"]
        self.integ = self.box.integ
        fs = float(self.values["sample_rate_hz"])
        rate = float(self.values["publish_rate_hz"])
        self.block_samples = max(1, round(fs / rate))
        qos = telemetry_qos(rate)
        self.pubs = {key: self.create_publisher(Float64MultiArray, topic, qos)
                     for key, topic in stage1_topics(int(self.values["stages"])).items()}
        self.train_pubs = [(stage, key, self.create_publisher(Float64MultiArray, topic, qos))
                           for topic, (stage, key)
                           in train_topics(int(self.values["stages"])).items()]
        self.accel_pub = self.create_publisher(Float64MultiArray, ACCEL_TOPIC, qos)
        self.accel2_pub = (self.create_publisher(Float64MultiArray, ACCEL2_TOPIC, qos)
                           if self.values["accel2_bearing"] != "none" else None)
        mesh = int(self.values["stages"]) >= 1   # stages 0: no mesh reaches a sensor
        plot_rate = float(self.values["plot_rate_hz"])
        self.plot = (PlotStreams(self, fs, float(self.values["accel_rate_hz"]), plot_rate,
                                 mesh=mesh)
                     if plot_rate > 0 else None)
        view_rate = float(self.values["live_view_rate_hz"])
        self.view = LiveView(self, view_rate, mesh=mesh) if view_rate > 0 else None
        self._syncing = False  # True while this node sets the partner of a coupled pair
        self.clock_pub = (self.create_publisher(Clock, "/clock", 10)
                          if self.values["publish_clock"] else None)
        self.diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.params_pub = self.create_publisher(String, PARAMETERS_TOPIC, latched)
        self.condition_pub = self.create_publisher(String, CONDITION_TOPIC, latched)
        self._publish_conditions()
        self._publish_parameters()
        self.add_pre_set_parameters_callback(coerce_integers)
        self.add_on_set_parameters_callback(self._validate)
        self.add_post_set_parameters_callback(self._apply)
        now = time.monotonic()
        self.pacer = Pacer(self.block_samples / fs, float(self.values["real_time_factor"]), now)
        self.samples_published = 0
        self.last_speed_rpm = float(self.values["input_speed_rpm"])
        self.last_omega_h = float(self.values["omega_h"])
        self.non_finite_restarts = 0
        self.last_error = ""
        self.events = 0
        self._diag_wall, self._diag_samples = now, 0
        self.physics_cpu_s, self._diag_physics = 0.0, 0.0
        # gear_node is a clock source: its timers run on the wall clock, so it streams the
        # same with use_sim_time:=true (where ROS-time timers would wait for a /clock).
        self.timer = lifecycle.wall_timer(self, self._timer_period(), self._on_timer)
        self.diag_timer = lifecycle.wall_timer(self, 1.0, self._publish_diagnostics)
        if self.get_parameter("use_sim_time").value:
            self.get_logger().warning(
                "use_sim_time is true, but gear_node is itself the source of simulation time: "
                "it keeps pacing by the wall clock (real_time_factor) and publishes /clock "
                "(publish_clock); only the stamps of its /diagnostics follow /clock")
        self.get_logger().info(
            f"streaming {fs:g} Hz in blocks of {self.block_samples} at f_n = "
            f"{self.box.params['natural_frequency_hz']:g} Hz, real_time_factor = "
            f"{self.values['real_time_factor']:g}")

    def _load_kernels(self) -> None:
        """Run one block of a throwaway copy of the gearbox and of the plot streams: every
        kernel the stream uses is loaded (or compiled) now, while a signal still ends the
        process at once (nodes/stop.py), not inside the first timer callback."""
        fs = float(self.values["sample_rate_hz"])
        GearboxRun(dict(self.values)).step(
            max(1, round(fs / float(self.values["publish_rate_hz"]))))
        if float(self.values["plot_rate_hz"]) > 0:
            resample.load_kernel()

    def restart_pacing(self) -> None:
        """Anchor the wall-clock schedule at this moment (the next block is due now), and the
        timer's ticks with it: a tick just before a block's due time would find nothing,
        and the block would wait a whole period for the next one."""
        self.pacer.set_real_time_factor(self.pacer.real_time_factor, time.monotonic())
        self._restart_timer()

    def _restart_timer(self) -> None:
        self.timer.cancel()
        self.destroy_timer(self.timer)
        self.timer = lifecycle.wall_timer(self, self._timer_period(), self._on_timer)

    @property
    def _free_run(self) -> bool:
        return self.pacer.real_time_factor <= 0.0

    def _timer_period(self) -> float:
        # One tick per block: the timer starts after the pacer's anchor and never fires
        # early, so each tick finds exactly the block due at it (half-period ticks woke the
        # process twice as often, every other time for nothing).
        return 0.001 if self._free_run else self.pacer.block_period_s / max(
            self.pacer.real_time_factor, 1e-9)

    # Parameters: validate without side effects, apply after they are set.
    def _validate(self, params: list[Parameter]) -> SetParametersResult:
        result, values = validate_update(self, params, SCOPES)
        if not result.successful or self._syncing:
            return result
        try:  # the derived partners and the whole gear pair must be valid too
            GearPair.from_params(resolve(values, base=self.values))
        except GearSimError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        return result

    def _apply(self, params: list[Parameter]) -> None:
        _, values = validate_update(self, params, SCOPES)
        if not values or self._syncing:
            return  # only parameters rclpy owns (use_sim_time, ...), or our own partner update
        resolved = resolve(values, base=self.values)
        partners = {k: v for k, v in resolved.items() if k not in values and v != self.values[k]}
        self.values = resolved
        if "scenario_running" in values:
            self.box.paused = not values["scenario_running"]
        self.box.set_params(values)
        self._publish_conditions()
        if "real_time_factor" in values:
            self.pacer.set_real_time_factor(float(values["real_time_factor"]), time.monotonic())
            # The timer period follows the pace (and free-running polls every millisecond).
            self._restart_timer()
        if partners:  # keep `ros2 param get` true for the member that followed
            self._syncing = True
            try:
                self.set_parameters([Parameter(k, value=v) for k, v in partners.items()])
            finally:
                self._syncing = False
        self._publish_parameters()
        self.get_logger().info("parameters set: " + ", ".join(
            f"{k}={v}" for k, v in values.items()) + "".join(
            f"; {k} follows: {v:.6g}" for k, v in partners.items() if isinstance(v, float)))

    def _publish_conditions(self) -> None:
        """The ground truth on gear/condition: at start and at every change (and then the
        parameters in force, which a scenario's step has changed)."""
        conditions = self.box.pop_conditions()
        for condition in conditions:
            self.condition_pub.publish(String(data=yaml.safe_dump(condition, sort_keys=False)))
        if conditions and self.box.scenario is not None:
            self._publish_parameters()

    def _publish_parameters(self) -> None:
        """Every value in force on gear/parameters (latched), so recordings carry them: the
        node's parameters, updated with what a scenario has set."""
        values = {**self.values, **self.box.params}
        self.params_pub.publish(String(data=yaml.safe_dump(values, sort_keys=False)))

    # Streaming.
    def _on_timer(self) -> None:
        if self._free_run:
            deadline = time.monotonic() + self.pacer.free_run_budget_s
            while time.monotonic() < deadline:
                self._publish_block()
            return
        # A quarter period of slack: a tick that the executor fires a little early (or
        # exactly on time, with the clocks read in the other order) still finds its block.
        for _ in range(self.pacer.due(time.monotonic() + 0.25 * self._timer_period())):
            self._publish_block()

    def _next_block(self) -> Block:
        t0 = time.thread_time()   # this thread's CPU: what the physics itself costs
        block = self.box.step(self.block_samples)
        self.physics_cpu_s += time.thread_time() - t0
        if block.finite:
            return block
        # Never publish a non-finite state: keep the finite samples, restart from rest.
        self.non_finite_restarts += 1
        t_s = self.integ.sample_index / float(self.values["sample_rate_hz"])
        self.last_error = f"non-finite state at t = {t_s:.6f} s; restarted from rest"
        self.get_logger().error(self.last_error)
        self.integ.reset()
        rest = self.box.step(self.block_samples - len(block))
        return Block.concatenate([block, rest])

    def _publish_block(self) -> None:
        block = self._next_block()
        msgs = [(pub, pairs_cdr(block.time_s, getattr(block, key)))
                for key, pub in self.pubs.items()]
        msgs += [(pub, pairs_cdr(block.time_s, getattr(block.stage(stage), key)))
                 for stage, key, pub in self.train_pubs]
        msgs.append((self.accel_pub, pairs_cdr(block.accel_time_s, block.acceleration)))
        if self.accel2_pub is not None:
            msgs.append((self.accel2_pub, pairs_cdr(block.accel2_time_s, block.acceleration2)))
        # Signals never interrupt this (they only set a flag): all four topics carry every block.
        for pub, msg in msgs:
            pub.publish(msg)
        if self.plot is not None:
            self.plot.publish(block)
        if self.view is not None:
            self.view.push(block)
        self.samples_published += len(block)
        self.last_speed_rpm = float(block.shaft1_speed_rpm[-1])
        self.last_omega_h = float(block.omega_h[-1])
        self.events += block.events
        self.pacer.produced()
        if self.clock_pub is not None:
            self.clock_pub.publish(sim_time_msg(float(block.time_s[-1])))
        self._publish_conditions()

    def drain(self) -> None:
        """At shutdown: give reliable subscribers the chance to acknowledge the last blocks."""
        plot = self.plot.publishers if self.plot is not None else []
        view = self.view.publishers if self.view is not None else []
        train = [pub for _, _, pub in self.train_pubs]
        second = [self.accel2_pub] if self.accel2_pub is not None else []
        lifecycle.wait_for_acks([*self.pubs.values(), *train, self.accel_pub, *second, *plot,
                                 *view])

    def _publish_diagnostics(self) -> None:
        now = time.monotonic()
        fs = float(self.values["sample_rate_hz"])
        rtf = (self.samples_published - self._diag_samples) / fs / max(now - self._diag_wall,
                                                                         1e-9)
        physics = (self.physics_cpu_s - self._diag_physics) / max(now - self._diag_wall, 1e-9)
        self._diag_wall, self._diag_samples = now, self.samples_published
        self._diag_physics = self.physics_cpu_s
        status = DiagnosticStatus(name=f"{self.get_fully_qualified_name()}: simulation",
                                  hardware_id=self.get_fully_qualified_name())
        stats = self.pacer.stats
        if self.last_error:
            status.level, status.message = DiagnosticStatus.ERROR, self.last_error
            self.last_error = ""
        elif stats.overruns:
            status.level = DiagnosticStatus.WARN
            status.message = f"cannot keep up: {stats.overruns} overruns"
        else:
            status.level, status.message = DiagnosticStatus.OK, "streaming"
        pairs = {
            "real_time_factor_achieved": f"{rtf:.4f}",
            "real_time_factor_requested": f"{self.pacer.real_time_factor:g}",
            "samples_published": str(self.samples_published),
            "blocks_published": str(stats.blocks),
            "sim_time_s": f"{self.samples_published / fs:.6f}",
            "overruns": str(stats.overruns),
            "late_callbacks": str(stats.late_callbacks),
            "non_finite_restarts": str(self.non_finite_restarts),
            "contact_events": str(self.events),
            # CPU of the integration (gearbox, sensors, scenario) since the last report, in
            # % of one core: the node's process CPU beyond it is messages, pacing and views
            "physics_cpu_percent": f"{100 * physics:.2f}",
            "input_speed_rpm": f"{self.last_speed_rpm:.6g}",
            "mesh_frequency_hz": f"{self.integ.scale.mesh_frequency_hz(self.last_omega_h):.6g}",
        }
        lifecycle.publish_status(self, self.diag_pub, status, pairs)



def on_exit(node: GearNode) -> None:
    node.drain()
    name = node.get_fully_qualified_name().lstrip("/")
    print(f"{name}: published {node.samples_published} samples in "
          f"{node.pacer.stats.blocks} blocks per topic", file=sys.stderr)


def main(args: list[str] | None = None) -> int:
    return lifecycle.run(GearNode, NODE_NAME, args, on_exit, events=True)


if __name__ == "__main__":
    sys.exit(main())
