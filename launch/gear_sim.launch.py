"""Start the virtual gearbox: gear_node and diagnostics_node with config/gear_sim.yaml.

    ros2 launch gear_sim_ros gear_sim.launch.py namespace:=box1
"""

from __future__ import annotations

import os

from ament_index_python.packages import get_package_share_directory
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from launch import LaunchDescription

PACKAGE = "gear_sim_ros"


def generate_launch_description() -> LaunchDescription:
    params = os.path.join(get_package_share_directory(PACKAGE), "config", "gear_sim.yaml")
    namespace = LaunchConfiguration("namespace")
    return LaunchDescription([
        DeclareLaunchArgument("namespace", default_value="",
                              description="namespace of this gearbox's topics"),
        Node(package=PACKAGE, executable="gear_node", name="gear_node", namespace=namespace,
             parameters=[params], output="screen", emulate_tty=True),
        Node(package=PACKAGE, executable="diagnostics_node", name="diagnostics_node",
             namespace=namespace, parameters=[params], output="screen", emulate_tty=True),
    ])
