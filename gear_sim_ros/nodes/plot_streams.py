"""gear_node's plot-friendly streams: each block resampled (anti-aliased) to plot_rate_hz
and published as one stamped message per sample (gear_sim_ros/io/stamped.py)."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray
from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Imu, JointState

from gear_sim_ros.analysis.resample import ResampleError, StreamResampler
from gear_sim_ros.errors import GearSimError
from gear_sim_ros.io.stamped import (
    PLOT_ACCEL_TOPIC,
    PLOT_SIGNALS,
    PLOT_SIGNALS_TOPIC,
    accel_template,
    signals_template,
    stamps_ns,
)
from gear_sim_ros.model.integrator import Block


class _Stream:
    """One stamped stream: its resampler, publisher and message template, and whether it
    is paused (no subscriber) since its last message."""

    def __init__(self, resampler: StreamResampler, publisher: Publisher, template: Any,
                 rate_hz: float) -> None:
        self.resampler, self.publisher, self.template = resampler, publisher, template
        self.rate_hz = rate_hz
        self.paused = False

    def feed(self, first_index: int, rows: Callable[[], NDArray[np.float64]]) -> None:
        """Resample and publish the inputs from ``first_index`` on (``rows`` builds them,
        channels x n) while subscribed; a stream taken up again restarts at them."""
        if not self.publisher.get_subscription_count():
            self.paused = True
            return
        if self.paused:
            self.resampler.restart_at(first_index)
            self.paused = False
        k0, values = self.resampler.push(rows())
        if values.shape[1]:
            stamps = stamps_ns(k0, values.shape[1], self.rate_hz)
            for msg in self.template.build(stamps, values.T):
                self.publisher.publish(msg)


# What a machine without a mesh (stages 0) has none of: its virtual pair's kinematics
# turn shaft 1, but no tooth force reaches a sensor and there is no shaft 2.
MESH_SIGNALS = ("p", "velocity", "mesh_force", "backlash", "dte_um", "mesh_force_n",
                "shaft2_speed_rpm")


def signal_rows(block: Block, mesh: bool = True) -> NDArray[np.float64]:
    """gear/plot/signals' channels of a block (channels x n); NaN for what a machine
    without a mesh does not have, as the live view's levels."""
    rows = np.vstack([getattr(block, f) for f in PLOT_SIGNALS])   # a new array: ours
    if not mesh:
        rows[[i for i, name in enumerate(PLOT_SIGNALS) if name in MESH_SIGNALS]] = np.nan
    return rows


class PlotStreams:
    """The two stamped streams of one gear_node."""

    def __init__(self, node: Node, sample_rate_hz: float, accel_rate_hz: float,
                 rate_hz: float, mesh: bool = True) -> None:
        self.mesh = mesh
        try:
            signals = StreamResampler(sample_rate_hz, rate_hz, len(PLOT_SIGNALS))
            accel = StreamResampler(accel_rate_hz, rate_hz, 1)
        except ResampleError as exc:
            raise GearSimError(f"plot_rate_hz = {rate_hz:g}: {exc}; or set plot_rate_hz "
                               "to 0 to turn the plot streams off") from None
        self.accel_rate_hz = accel_rate_hz
        # Five seconds of history: a reliable subscriber starved of CPU for that long on a
        # loaded machine still gets every message (two seconds lost runs of them).
        qos = QoSProfile(reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST,
                         depth=max(100, math.ceil(5 * rate_hz)),
                         durability=DurabilityPolicy.VOLATILE)
        self.signals = _Stream(signals, node.create_publisher(JointState, PLOT_SIGNALS_TOPIC, qos),
                               signals_template(), rate_hz)
        self.accel = _Stream(accel, node.create_publisher(Imu, PLOT_ACCEL_TOPIC, qos),
                             accel_template(), rate_hz)

    @property
    def publishers(self) -> list[Publisher]:
        return [self.signals.publisher, self.accel.publisher]

    def publish(self, block: Block) -> None:
        """Resample the block and publish its messages, for each stream only while it has a
        subscriber: 2000 messages a second through DDS cost a node with no plotting tool
        attached as much as its physics, and so did filtering for nobody. A stream taken
        up again restarts its filter at the block (resample.py: restart_at), so its samples
        and stamps are those of an uninterrupted run from its first message on."""
        self.signals.feed(block.sample0, lambda: signal_rows(block, self.mesh))
        if block.acceleration.shape[0]:
            self.accel.feed(round(float(block.accel_time_s[0]) * self.accel_rate_hz),
                            lambda: block.acceleration[np.newaxis, :])
