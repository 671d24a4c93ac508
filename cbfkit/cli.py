"""Command line: ``python -m cbfkit reproduce NAME [--json] [--save-trajectories DIR]``."""
from __future__ import annotations

import argparse
import json
import math
import sys

from . import __version__, claims
from .experiments import REGISTRY, get


def _fmt(v) -> str:
    if isinstance(v, float):
        return f"{v:.6g}" if math.isfinite(v) else str(v)
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k}={_fmt(x)}" for k, x in v.items()) + "}"
    return "-" if v is None else str(v)


def print_table(rows: list[dict], out=sys.stdout) -> None:
    """Plain-text table of row dicts (columns: the union of keys, in first-seen order)."""
    if not rows:
        print("(no rows)", file=out)
        return
    cols = list(dict.fromkeys(k for r in rows for k in r))
    cells = [[_fmt(r.get(c)) for c in cols] for r in rows]
    w = [max(len(c), *(len(r[i]) for r in cells)) for i, c in enumerate(cols)]
    print("  ".join(c.ljust(w[i]) for i, c in enumerate(cols)), file=out)
    for r in cells:
        print("  ".join(x.ljust(w[i]) for i, x in enumerate(r)), file=out)


def _json_default(o):
    try:
        import numpy as np
        if isinstance(o, np.generic):
            return o.item()
        if isinstance(o, np.ndarray):
            return o.tolist()
    except ImportError:  # pragma: no cover
        pass
    raise TypeError(f"not JSON serialisable: {type(o)}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m cbfkit",
        description="cbfkit: reproduce the experiments of cbfkit-book (CBF-QP, MPC-CBF).")
    parser.add_argument("--version", action="version", version=f"cbfkit {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("list", help="list the reproducible experiments")
    rep = sub.add_parser("reproduce", help="run one experiment and print its table rows",
                         description="Experiments: " + "; ".join(f"{k}: {v[1]}" for k, v in REGISTRY.items()))
    rep.add_argument("name", choices=sorted(REGISTRY), help="experiment name")
    rep.add_argument("--json", action="store_true", help="one JSON object per row (JSON lines)")
    rep.add_argument("--save-trajectories", metavar="DIR", default=None,
                     help="write one CSV per row into DIR (experiments that simulate)")
    claims.add_parser(sub)
    args = parser.parse_args(argv)
    if args.command == "claims":
        return claims.run(args)
    if args.command == "list":
        for k, (_, desc) in sorted(REGISTRY.items()):
            print(f"{k:16s} {desc}")
        return 0
    rows = get(args.name)(save_trajectories=args.save_trajectories)
    if args.json:
        for r in rows:
            print(json.dumps(r, default=_json_default))
    else:
        print_table(rows)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
