"""Helpers for integration tests: node processes over real DDS and a listener in this process."""

from __future__ import annotations

import signal
import subprocess
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import rclpy
import yaml
from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.msg import SetParametersResult
from rcl_interfaces.srv import DescribeParameters, GetParameters, SetParameters
from rclpy.node import Node
from rclpy.parameter import Parameter

from conftest import executable, ros_env


def ros_node(name: str) -> Iterator[Node]:
    """A node in this test process for a module's tests (rclpy init and shutdown around it)."""
    rclpy.init()
    node = Node(name)
    yield node
    node.destroy_node()
    rclpy.try_shutdown()


class NodeProcess:
    """A node executable run as its own process; stop() returns (exit code, stdout, stderr)."""

    def __init__(self, name: str, *args: str, cwd: str | None = None,
                 process_group: int | None = None, env: dict[str, str] | None = None) -> None:
        """``process_group``: 0 starts a new group led by this process, N joins group N;
        ``env``: variables set over ros_env()'s."""
        self.proc = subprocess.Popen([executable(name), *args], env={**ros_env(), **(env or {})},
                                     cwd=cwd,
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                     process_group=process_group)

    def alive(self) -> bool:
        return self.proc.poll() is None

    def stop(self, sig: int | None = signal.SIGINT,
             timeout: float = 20.0) -> tuple[int, str, str]:
        """Send ``sig`` (None: none, it was sent already) and wait for the exit."""
        if sig is not None and self.proc.poll() is None:
            self.proc.send_signal(sig)
        try:
            out, err = self.proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            out, err = self.proc.communicate()
            raise AssertionError(f"process did not stop within {timeout} s:\n{err}") from None
        return self.proc.returncode, out, err

    def __enter__(self) -> NodeProcess:
        return self

    def __exit__(self, *exc: object) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.communicate()


def wait_for(pred: Callable[[], bool], timeout: float, what: str) -> None:
    """Poll ``pred`` (no spinning) until it holds; AssertionError after ``timeout`` s."""
    end = time.monotonic() + timeout
    while not pred():
        if time.monotonic() > end:
            raise AssertionError(f"timed out after {timeout} s waiting for {what}")
        time.sleep(0.05)


def metadata_count(path: Path) -> int:
    """Messages a rosbag2 directory's metadata.yaml counts so far (0 before the first)."""
    try:
        meta = yaml.safe_load((path / "metadata.yaml").read_text())
        return int(meta["rosbag2_bagfile_information"]["message_count"])
    except (OSError, TypeError, KeyError, yaml.YAMLError):
        return 0


def spin_until(node: Node, done: Callable[[], bool], timeout: float, what: str) -> None:
    deadline = time.monotonic() + timeout
    while not done():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout} s waiting for {what}")
        rclpy.spin_once(node, timeout_sec=0.05)


def call(node: Node, client: Any, request: Any, timeout: float = 20.0) -> Any:
    if not client.wait_for_service(timeout_sec=timeout):
        raise AssertionError(f"service {client.srv_name} not available")
    future = client.call_async(request)
    spin_until(node, future.done, timeout, f"reply from {client.srv_name}")
    return future.result()


class ParamClient:
    """get/set/describe on another node's parameter services."""

    def __init__(self, node: Node, target: str) -> None:
        self.node = node
        self.set_cli = node.create_client(SetParameters, f"{target}/set_parameters")
        self.get_cli = node.create_client(GetParameters, f"{target}/get_parameters")
        self.desc_cli = node.create_client(DescribeParameters, f"{target}/describe_parameters")

    def set(self, **values: Any) -> list[SetParametersResult]:
        req = SetParameters.Request()
        req.parameters = [_to_msg(k, v) for k, v in values.items()]
        return list(call(self.node, self.set_cli, req).results)

    def get(self, *names: str) -> list[Any]:
        req = GetParameters.Request(names=list(names))
        return [Parameter.from_parameter_msg(ParameterMsg(name=n, value=v)).value
                for n, v in zip(names, call(self.node, self.get_cli, req).values, strict=True)]

    def describe(self, *names: str) -> list[Any]:
        req = DescribeParameters.Request(names=list(names))
        return list(call(self.node, self.desc_cli, req).descriptors)


def _to_msg(name: str, value: Any) -> ParameterMsg:
    return Parameter(name, value=value).to_parameter_msg()
