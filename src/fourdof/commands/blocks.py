"""``fourdof blocks``: print the chain of ownership (which block takes and gives what)."""

from __future__ import annotations

import argparse


def register(sub) -> None:
    p = sub.add_parser("blocks", help="print which block owns which output",
                       description="Print the chain of ownership between the model's blocks.")
    p.add_argument("--json", action="store_true", help="as JSON")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..blocks import BLOCKS, ownership_table
    from ..io import dumps_json

    if args.json:
        print(dumps_json([{"block": b.name, "module": b.module, "takes": list(b.takes),
                           "gives": list(b.gives)} for b in BLOCKS]))
    else:
        print(ownership_table())
    return 0
