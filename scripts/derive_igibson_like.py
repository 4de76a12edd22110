#!/usr/bin/env python
"""Derive ``plugins/simulator/data/igibson_like.json`` from the installed bddl package.

For each of the 15 iGibson interactive houses used by MoMa-LLM, it keeps the room
program (room labels and types) and the furniture inventory of each room, from bddl's
``generated_data/combined_room_object_list.json`` (MIT licence, Stanford Vision and
Learning Lab). bddl names are mapped to this project's receptacle categories with the
room-aware alias table of ``derive_priors.py``; counts are capped so modular kitchen
units (iGibson models a kitchen as dozens of cabinet pieces) become a few units. Rooms
whose mapped inventory is empty are furnished from the priors at build time.

    python scripts/derive_igibson_like.py
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from derive_priors import ROOM_TYPES, _rec, _room_type  # noqa: E402

TRAIN = ["Merom_0", "Benevolence_0", "Pomaria_0", "Wainscott_1", "Rs", "Ihlen_0", "Beechwood_1", "Ihlen_1"]
TEST = ["Benevolence_1", "Wainscott_0", "Pomaria_2", "Benevolence_2", "Beechwood_0", "Pomaria_1", "Merom_1"]
#: Caps per room on one category (the rest are modules of the same unit).
CAP = {"cabinet": 3, "kitchen_drawers": 2, "chair": 4, "countertop": 2, "bookcase": 2, "dresser": 2,
       "nightstand": 2, "floor_lamp": 1, "pot_plant": 1, "armchair": 2, "sofa": 2, "coffee_table": 1,
       "dining_table": 1, "breakfast_table": 1, "sink": 1, "toilet": 1, "bathtub": 1, "shower_stall": 1,
       "bathroom_cabinet": 1, "sideboard": 1, "shoe_cabinet": 1, "trash_can": 1, "stove": 1, "chest": 1,
       "desk": 1, "car": 1}
DEFAULT_CAP = 2


def derive(bddl_dir: Path) -> dict:
    scenes = json.loads((bddl_dir / "generated_data" / "combined_room_object_list.json").read_text())["scenes"]
    houses = {}
    for name in TRAIN + TEST:
        key = f"{name}_int"
        rooms = []
        for label in sorted(scenes[key], key=_room_order):
            rtype = _room_type(label)
            if rtype not in ROOM_TYPES:
                raise SystemExit(f"{key}: room type {rtype!r} has no entry in derive_priors.ROOM_TYPES")
            counts: dict[str, int] = {}
            for model, n in scenes[key][label].items():
                rec = _rec(model.split("-")[0], rtype)
                if rec is not None:
                    counts[rec] = counts.get(rec, 0) + int(n)
            furniture = []
            for rec in sorted(counts):
                furniture += [rec] * min(counts[rec], CAP.get(rec, DEFAULT_CAP))
            entry = {"name": label, "type": rtype}
            if furniture:
                entry["furniture"] = furniture
                entry["fill"] = "exact"
            rooms.append(entry)
        houses[name] = {"bddl_scene": key, "rooms": rooms}
    import bddl  # for the version string only

    version = getattr(bddl, "__version__", None) or _dist_version()
    return {
        "about": "Room programs and furniture inventories of the 15 iGibson interactive houses used by "
                 "MoMa-LLM, derived by scripts/derive_igibson_like.py.",
        "attribution": "Derived from bddl (BEHAVIOR Domain Definition Language), "
                       "generated_data/combined_room_object_list.json, Copyright (c) 2021 Stanford Vision and "
                       "Learning Lab, MIT License. Category names mapped to momallm-pipeline receptacles.",
        "bddl_version": version,
        "split": {"train": TRAIN, "test": TEST},
        "houses": houses,
    }


def _room_order(label: str) -> tuple[str, int]:
    base, _, k = label.rpartition("_")
    return (base, int(k) if k.isdigit() else 0)


def _dist_version() -> str:
    from importlib.metadata import version

    return version("bddl")


def main(argv: list[str] | None = None) -> int:
    import bddl

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bddl", type=Path, default=Path(os.path.dirname(bddl.__file__)))
    ap.add_argument("--out", type=Path, default=Path(__file__).resolve().parents[1] / "plugins" / "simulator" / "data"
                    / "igibson_like.json")
    args = ap.parse_args(argv)
    data = derive(args.bddl)
    args.out.write_text(json.dumps(data, indent=1) + "\n")
    n = {k: len(v["rooms"]) for k, v in data["houses"].items()}
    print(f"wrote {args.out}: {len(n)} houses, rooms per house {n}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())



