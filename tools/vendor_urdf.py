#!/usr/bin/env python3
"""Copy the URDFs of the built-in ``ur5``, ``panda``, ``solo12`` and ``talos_legs`` from
example-robot-data into src/kinegen/robots/, keeping links, joints and inertials (visual, collision,
gazebo and transmission elements dropped: kinegen needs no meshes). ``talos_legs`` is Talos's
talos_reduced.urdf with every joint but the twelve leg joints made fixed at 0 (torso, head, arms and
grippers locked, their inertia carried by the base), as example-robot-data's talos_legs loader
locks them. With --check, fail if they differ.

    pip install example-robot-data   # or: pip install '.[urdf]'
    python tools/vendor_urdf.py [--check] [--wheel path/to/example_robot_data-*.whl]
"""
from __future__ import annotations

import argparse
import importlib.metadata
import sys
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SOURCES = {"ur5": ("ur_description/urdf/ur5_robot.urdf", "ur_description/LICENSE", "BSD (ROS-Industrial universal_robot ur_description)"),
           "panda": ("panda_description/urdf/panda.urdf", "panda_description/LICENSE", "Apache-2.0 (Franka Emika)"),
           "solo12": ("solo_description/robots/solo12.urdf", "solo_description/README.md",
                      "BSD-3-Clause (Open Dynamic Robot Initiative, solo_description)"),
           "talos_legs": ("talos_data/robots/talos_reduced.urdf", "talos_data/README.md",
                          "Apache-2.0 (PAL Robotics talos_robot)")}
LOCK_ALL_BUT = {"talos_legs": "leg_"}  # joints not starting with this prefix become fixed at 0
DROP = {"visual", "collision", "gazebo", "transmission"}
PREFIX = "cmeel.prefix/share/example-robot-data/robots/"


def _reader(wheel: str | None):
    if wheel:
        z = zipfile.ZipFile(wheel)
        version = Path(wheel).name.split("-")[1]
        return (lambda rel: z.read(PREFIX + rel).decode("utf-8")), version
    dist = importlib.metadata.distribution("example-robot-data")
    base = Path(dist.locate_file(PREFIX))
    return (lambda rel: (base / rel).read_text(encoding="utf-8")), dist.version


def stripped(text: str, name: str, version: str, license_: str) -> str:
    root = ET.fromstring(text)
    for parent in root.iter():
        for child in list(parent):
            if child.tag in DROP:
                parent.remove(child)
    keep = LOCK_ALL_BUT.get(name)
    locked = []
    if keep is not None:
        for joint in root.findall("joint"):
            if joint.get("type") != "fixed" and not joint.get("name", "").startswith(keep):
                joint.set("type", "fixed")
                locked.append(joint.get("name"))
    ET.indent(root, space="  ")
    body = ET.tostring(root, encoding="unicode")
    return (f'<?xml version="1.0" encoding="utf-8"?>\n<!-- {name}: from example-robot-data {version} '
            f'(robots/{SOURCES[name][0]}), license {license_};\n'
            f'     meshes, collision, gazebo and transmission elements removed by tools/vendor_urdf.py'
            + (f';\n     joints made fixed at 0 (locked): {", ".join(locked)}' if locked else '') + ' -->\n'
            f'{body}\n')


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--check", action="store_true")
    ap.add_argument("--wheel", help="an example_robot_data wheel instead of the installed package")
    args = ap.parse_args()
    read, version = _reader(args.wheel)
    differ = []
    for name, (rel, _, license_) in SOURCES.items():
        text = stripped(read(rel), name, version, license_)
        out = ROOT / "src" / "kinegen" / "robots" / f"{name}.urdf"
        if args.check:
            if not out.exists() or out.read_text(encoding="utf-8") != text:
                differ.append(out.name)
        else:
            out.write_text(text, encoding="utf-8")
            print(f"wrote {out}")
    if differ:
        print("differ from example-robot-data:", ", ".join(differ))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
