"""Convert a UIUC propeller table (C_T, C_P) into the stack's rpm/J/C_Q/C_F table.

    python -m wind_vector_estimator.cli.uiuc IN.csv OUT.csv

writes ``rpm, advance_ratio, torque_coefficient, thrust_coefficient`` (C_Q = C_P / 2 pi,
see :mod:`wind_vector_estimator.core.propeller.uiuc`). A table the estimator could not
use is refused (exit code 2) and nothing is written.
"""

from __future__ import annotations

import argparse
import sys

from wind_vector_estimator.core.propeller.characteristic import TableError
from wind_vector_estimator.core.propeller.uiuc import (
    load_uiuc,
    read_uiuc,
    uiuc_curves,
    write_maps_csv,
)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m wind_vector_estimator.cli.uiuc",
                                     description=__doc__.split("\n")[0])
    parser.add_argument("input")
    parser.add_argument("output")
    args = parser.parse_args(argv)
    try:
        load_uiuc(args.input)  # refuse a table the estimator could not use, before writing
        curves = uiuc_curves(read_uiuc(args.input))
    except TableError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    write_maps_csv(args.output, curves)
    print(f"wrote {sum(len(t) for _, t in curves)} points in {len(curves)} curves "
          f"({', '.join(f'{r:.0f}' for r, _ in curves)} rpm) to {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
