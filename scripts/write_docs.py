"""Writes the generated reference pages docs/scenario.md, docs/cli.md and
docs/api.md from the code (isac_drake/apps/reference.py).

    python scripts/write_docs.py [--check]

--check writes nothing and exits 1 when a page is out of date.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from isac_drake.apps.reference import pages, undocumented_keys

DOCS = Path(__file__).resolve().parents[1] / "docs"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--check", action="store_true", help="only say which pages are stale")
    args = p.parse_args(argv)
    missing = undocumented_keys()
    if missing:
        print("scenario keys without a meaning or a unit (isac_drake/sim/configs.py): "
              + ", ".join(missing))
        return 1
    stale = []
    for name, text in pages().items():
        path = DOCS / name
        if path.exists() and path.read_text() == text:
            continue
        stale.append(name)
        if not args.check:
            path.write_text(text)
    print(("stale: " if args.check else "wrote: ") + (", ".join(stale) or "nothing"))
    return 1 if args.check and stale else 0


if __name__ == "__main__":
    raise SystemExit(main())
