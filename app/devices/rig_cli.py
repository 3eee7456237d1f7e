"""`teleop rig check | serve | zero`: the rig file's commands (docs/hardware.md)."""

from __future__ import annotations

import argparse
import sys

EXIT_OK, EXIT_BAD_INPUT = 0, 2


def add_rig_parser(sub: argparse._SubParsersAction) -> None:
    rig = sub.add_parser("rig", help="rig files: check them, serve the target emulator, zero the sensors")
    rs = rig.add_subparsers(dest="rig_command", metavar="RIG_COMMAND")
    c = rs.add_parser("check", help="validate rig files; exit 2 with every problem listed")
    c.add_argument("rigs", nargs="+", metavar="RIG.yaml", help="rig files to check (rigs/*.yaml)")

    s = rs.add_parser("serve", help="the target emulator: the simulated rig behind wire protocol v1")
    s.add_argument("--rig", default="loopback", metavar="RIG.yaml", help="rig file (default: rigs/loopback.yaml)")
    s.add_argument("--port", type=int, default=None, help="UDP port (default: the rig file's target_port; 0: any)")
    s.add_argument("--lockstep", action="store_true", help="one tick per command (faster than real time)")
    s.add_argument("--drop", type=float, default=0.0, metavar="P", help="drop each packet with probability P")
    s.add_argument("--delay-ms", type=float, default=0.0, metavar="D", help="delay each sensor packet by D ms")
    s.add_argument("--jitter-ms", type=float, default=0.0, metavar="J", help="plus a uniform 0–J ms")
    s.add_argument("--duplicate", type=float, default=0.0, metavar="P", help="send a sensor packet twice (P)")
    s.add_argument("--corrupt", type=float, default=0.0, metavar="P", help="flip a byte of a sensor packet (P)")
    s.add_argument("--estop-at", type=float, default=None, metavar="S",
                   help="press the hardware E-stop at target time S s (stays pressed)")
    s.add_argument("--amp-fault-at", type=float, default=None, metavar="S", help="an amplifier fault at S s")
    s.add_argument("--gauge-offset-sd-v", type=float, default=0.0, metavar="V",
                   help="gauge zero offsets drawn anew at every start (SD, volts); off by default")
    s.add_argument("--gauge-offset-v", type=float, default=0.0, metavar="V",
                   help="a fixed gauge zero offset (volts, every gauge) that only a tare removes; 0 by default")
    s.add_argument("--seed", type=int, default=0, help="seed of the simulated rig, participant and faults")
    s.add_argument("--height-m", type=float, default=None, help="the fit the simulated rig is built with")
    s.add_argument("--toe-offset-deg", type=float, default=None, help="the fit's toe offset (deg) of the simulated prosthesis")
    s.add_argument("--max-sessions", type=int, default=0, help="exit after N host sessions (0: never)")

    z = rs.add_parser("zero", help="tare the gauges and record the digit encoder offsets at the zero pose, from "
                                   "the live target, into a dated zero file beside the rig file")
    z.add_argument("rig", metavar="RIG.yaml", help="the rig file of the live target (its address, calibration)")
    z.add_argument("--height-m", type=float, default=None, help="the fit's height (zero pose: ankle 0°; default 0.08)")
    z.add_argument("--toe-offset-deg", type=float, default=None, help="the fit's toe offset (default 0)")
    z.add_argument("--ticks", type=int, default=500, help="samples averaged (default 500: 0.5 s)")


def rig_command(args: argparse.Namespace) -> int:
    if args.rig_command == "check":
        return cmd_check(args.rigs)
    if args.rig_command == "serve":
        from app.devices.udp.emulator import serve_main

        return serve_main(args)
    if args.rig_command == "zero":
        from app.core.params import Fit
        from app.devices.rig_zero import zero_main

        if args.ticks < 2:
            print("teleop rig zero: --ticks: at least 2", file=sys.stderr)
            return EXIT_BAD_INPUT
        fit = Fit(toe_offset_deg=args.toe_offset_deg if args.toe_offset_deg is not None else 0.0,
                  height_m=args.height_m if args.height_m is not None else 0.08)
        return zero_main(args.rig, fit, args.ticks)
    print("teleop rig: give check, serve or zero (teleop rig --help)", file=sys.stderr)
    return EXIT_BAD_INPUT


def cmd_check(paths: list[str]) -> int:
    from app.devices.rig_file import RigError, describe_rig, load_rig, resolve_rig_path

    bad = 0
    for p in paths:
        try:
            rig = load_rig(resolve_rig_path(p))
        except RigError as err:
            bad += 1
            for m in err.messages:
                print(m, file=sys.stderr)
            continue
        print(f"OK  {describe_rig(rig)}\n")
    if bad:
        print(f"{bad} of {len(paths)} rig file(s) invalid", file=sys.stderr)
        return EXIT_BAD_INPUT
    return EXIT_OK
