"""The ``opspace`` command line."""

import argparse
import sys

import opspace


def _load(name):
    return opspace.models.load(name)


def main(argv=None):
    parser = argparse.ArgumentParser(prog="opspace", description="opspace: robot kinematics, dynamics and control")
    sub = parser.add_subparsers(dest="command", required=True)
    p_info = sub.add_parser("info", help="print a model summary")
    p_info.add_argument("model", help="a built-in model name")
    p_demo = sub.add_parser("demo", help="run the demo on a built-in robot")
    p_demo.add_argument("--robot", default="planar_2r")
    args = parser.parse_args(argv)
    try:
        if args.command == "info":
            print(_load(args.model))
        elif args.command == "demo":
            robot = _load(args.robot)
            print(robot)
    except opspace.Error as e:
        print(f"opspace: error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
