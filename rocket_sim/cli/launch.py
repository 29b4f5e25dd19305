"""``rocket-sim launch``: the nodes of a ROS 2 YAML launch file, where ``ros2 launch`` is absent."""
from __future__ import annotations

import argparse


def _launch(args):
    from rocket_sim.ros.launch import main as launch
    return launch([args.file, *args.arguments])


def add_parsers(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("launch", help="start the nodes of a ROS 2 YAML launch file (where ros2 launch is absent)")
    p.add_argument("file")
    p.add_argument("arguments", nargs="*", metavar="NAME:=VALUE")
    p.set_defaults(func=_launch)
