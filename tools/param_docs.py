#!/usr/bin/env python3
"""Print every parameter of the stack as Markdown tables (the README's "Parameters").

Generated from the specs the nodes declare, so the documentation cannot drift from
the code (test/test_docs.py checks that README.md contains exactly this output).
Run inside the workspace: ``source setup.sh && python tools/param_docs.py --update``
rewrites the README's section between its parameters markers.
"""

from propeller_sim.params import SIM_NODE, SIM_ROTOR, SIMULATOR, VEHICLE, WALL
from wind_vector_estimator.config.schema import (
    CALIBRATE,
    FUSION,
    FUSION_NODE,
    OBSERVER,
    OBSERVER_NODE,
    PLAYER_NODE,
    RIG,
    ROTOR,
    WIND_WORLD,
)

SECTIONS = [
    ("Rig (every node reads these; key `/**`)", [RIG], ""),
    ("Per rotor (key `/**`, nested under the rotor's name)", [ROTOR], "<rotor>."),
    ("Observer node (key `/**/observer`)", [OBSERVER, OBSERVER_NODE], ""),
    ("Fusion node (key `/**/fusion`)", [FUSION, FUSION_NODE], ""),
    ("World-frame wind node (key `/**/wind_world`; also wind_replay with odometry)",
     [WIND_WORLD], ""),
    ("Simulator node (key `/**/propeller_sim`)", [SIMULATOR, SIM_NODE], ""),
    ("Simulator, vehicle motion mode and odometry (key `/**/propeller_sim`)", [VEHICLE], ""),
    ("Simulator, wall-contact mode (key `/**/propeller_sim`)", [WALL], ""),
    ("Simulator, per rotor (key `/**/propeller_sim`, nested under the rotor's name)",
     [SIM_ROTOR], "<rotor>."),
    ("Log player (key `/**/wind_player`)", [PLAYER_NODE], ""),
    ("Calibration (wind_calibrate; key `/**/wind_calibrate`)", [CALIBRATE], ""),
]


def cell(value) -> str:
    if isinstance(value, str):
        return f'`"{value}"`'
    if isinstance(value, float):
        return f"`{value:g}`"
    return f"`{value}`"


def markdown() -> str:
    out = []
    for title, tables, prefix in SECTIONS:
        out += [f"#### {title}", "", "| parameter | type | unit | default | meaning |",
                "|---|---|---|---|---|"]
        for table in tables:
            for spec in table.values():
                allowed = spec.allowed()
                allowed = f" {allowed[0].upper()}{allowed[1:]}." if allowed else ""
                out.append(f"| `{prefix}{spec.name}` | {spec.kind} | {spec.unit} | "
                           f"{'required' if spec.required else cell(spec.default)} | "
                           f"{spec.description}.{allowed} |")
        out.append("")
    return "\n".join(out).rstrip() + "\n"


BEGIN = "<!-- parameters:begin (generated: python tools/param_docs.py --update) -->\n"
END = "<!-- parameters:end -->\n"


def update_readme(path) -> None:
    text = path.read_text()
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    path.write_text(head + BEGIN + markdown() + END + tail)


if __name__ == "__main__":
    import sys
    from pathlib import Path

    if "--update" in sys.argv:
        update_readme(Path(__file__).resolve().parents[1] / "README.md")
    else:
        print(markdown(), end="")
