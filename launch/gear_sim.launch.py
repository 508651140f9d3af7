"""Start virtual gearboxes: gear_node and diagnostics_node per box, with config/gear_sim.yaml.

    ros2 launch gear_sim_ros gear_sim.launch.py                       # one box, root namespace
    ros2 launch gear_sim_ros gear_sim.launch.py namespace:=box1
    ros2 launch gear_sim_ros gear_sim.launch.py gearboxes:=box1,box2   # /box1 and /box2
    ros2 launch gear_sim_ros gear_sim.launch.py count:=3               # /box1 .. /box3
    ros2 launch gear_sim_ros gear_sim.launch.py foxglove:=true         # and foxglove_node

With several boxes only the first publishes /clock (gear_sim_ros/nodes/fleet.py).
"""

from __future__ import annotations

import os

from ament_index_python.packages import get_package_share_directory
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from gear_sim_ros.nodes.fleet import plan
from launch import LaunchContext, LaunchDescription

PACKAGE = "gear_sim_ros"


def _gearboxes(context: LaunchContext) -> list[Node]:
    params = os.path.join(get_package_share_directory(PACKAGE), "config", "gear_sim.yaml")
    boxes = plan(*(LaunchConfiguration(a).perform(context)
                   for a in ("namespace", "gearboxes", "count")))
    nodes = []
    for box in boxes:
        nodes.append(Node(package=PACKAGE, executable="gear_node", name="gear_node",
                          namespace=box.namespace,
                          parameters=[params, {"publish_clock": box.publish_clock}],
                          output="screen", emulate_tty=True))
        nodes.append(Node(package=PACKAGE, executable="diagnostics_node",
                          name="diagnostics_node", namespace=box.namespace,
                          parameters=[params], output="screen", emulate_tty=True))
    if LaunchConfiguration("foxglove").perform(context).lower() in ("true", "1", "yes"):
        # In the first box's namespace: its topics and its gear_node's parameters.
        nodes.append(Node(package=PACKAGE, executable="foxglove_node", name="foxglove_node",
                          namespace=boxes[0].namespace, parameters=[params], output="screen",
                          emulate_tty=True))
    return nodes


def generate_launch_description() -> LaunchDescription:
    return LaunchDescription([
        DeclareLaunchArgument("namespace", default_value="",
                              description="namespace of a single gearbox's topics"),
        DeclareLaunchArgument("gearboxes", default_value="",
                              description="comma-separated namespaces of several gearboxes; "
                                          "the first publishes /clock"),
        DeclareLaunchArgument("count", default_value="",
                              description="N gearboxes in /box1 .. /boxN; /box1 publishes /clock"),
        DeclareLaunchArgument("foxglove", default_value="false",
                              description="also start foxglove_node (ws://127.0.0.1:8765) for "
                                          "the first gearbox"),
        OpaqueFunction(function=_gearboxes),
    ])
