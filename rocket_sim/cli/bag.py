"""``rocket-sim bag``: check and repair rosbag2 MCAP bags (``reindex``, as ``ros2 bag reindex``)."""
from __future__ import annotations

import argparse
import json

from rocket_sim.io.bag import bag_problem, reindex


def _reindex(args):
    for directory in args.bags:
        problem = bag_problem(directory)
        report = reindex(directory)
        print(f"{report}" + (f" (was: {problem})" if problem else " (was already complete)"))
    return 0


def _check(args):
    problems = {directory: bag_problem(directory) for directory in args.bags}
    if args.json:
        print(json.dumps(problems))
    else:
        for directory, problem in problems.items():
            print(f"{directory}: {problem or 'complete'}")
    return 1 if any(problems.values()) else 0


def add_parsers(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("bag", help="check or repair rosbag2 MCAP bags")
    verbs = p.add_subparsers(dest="verb", required=True)
    r = verbs.add_parser("reindex", help="rebuild truncated MCAP files (a killed recorder) and a true metadata.yaml")
    r.add_argument("bags", nargs="+", metavar="DIR")
    r.set_defaults(func=_reindex)
    c = verbs.add_parser("check", help="say whether each bag is complete (exit 1 if one is not)")
    c.add_argument("bags", nargs="+", metavar="DIR")
    c.add_argument("--json", action="store_true")
    c.set_defaults(func=_check)
