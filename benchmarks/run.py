"""``make bench``: every benchmark, figures printed (not part of ``make test``)."""

from __future__ import annotations

import importlib
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

MODULES = ("bench_tire", "bench_kinematics", "bench_solver", "bench_analyses", "bench_engine")


def main() -> int:
    for name in MODULES:
        try:
            mod = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name == name:
                continue
            raise
        print(f"== {name}")
        mod.main()
    return 0


if __name__ == "__main__":
    sys.exit(main())
