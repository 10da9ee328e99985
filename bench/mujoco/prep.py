"""URDF preparation for bench/mujoco (see run.sh).

strip(src) -> the robot-sim file: the URDF with only its <link> and <joint> elements kept,
and of those every <visual>, <collision> and <dynamics> removed (so no friction, no damping,
no meshes), everything else (<transmission>, <gazebo>, <ros2_control>, <material>, ...)
dropped. Masses, inertias, origins, axes and limits are untouched.

for_mujoco(stripped, fixed_joints) -> MuJoCo's file: the same stripped text, with the
joints named in fixed_joints made type="fixed" (and their <mimic> removed), and a
<mujoco><compiler .../></mujoco> element that keeps MuJoCo from changing the dynamics:
inertias as given (inertiafromgeom="false", balanceinertia="false", boundmass and
boundinertia 0), no geoms (discardvisual), radians. Bodies behind fixed joints are fused
into their parents (fusestatic="true", MuJoCo's default for URDF: the lumping robot-sim
does too, MuJoCo's fastest form of the model); fusestatic=False keeps every body.
No armature, damping, friction loss or stiffness is added anywhere (the C timer prints
their sums to show it).
"""
import xml.etree.ElementTree as ET

STRIP_IN_LINKS_AND_JOINTS = ("visual", "collision", "dynamics")

MUJOCO_COMPILER = dict(
    angle="radian",
    discardvisual="true",
    fusestatic="true",
    inertiafromgeom="false",
    balanceinertia="false",
    boundmass="0",
    boundinertia="0",
    strippath="true",
)


def strip(src_text):
    root = ET.fromstring(src_text)
    if root.tag != "robot":
        raise ValueError("not a URDF: the root element is <%s>" % root.tag)
    for child in list(root):
        if child.tag not in ("link", "joint"):
            root.remove(child)
            continue
        for sub in list(child):
            if sub.tag in STRIP_IN_LINKS_AND_JOINTS:
                child.remove(sub)
    return ET.tostring(root, encoding="unicode") + "\n"


def for_mujoco(stripped_text, fixed_joints=(), fusestatic=True):
    root = ET.fromstring(stripped_text)
    names = {j.get("name"): j for j in root.findall("joint")}
    for name in fixed_joints:
        if name not in names:
            raise ValueError("no joint %r to fix" % name)
        j = names[name]
        j.set("type", "fixed")
        for sub in list(j):
            if sub.tag in ("mimic", "limit", "axis"):
                j.remove(sub)
    mj = ET.Element("mujoco")
    ET.SubElement(mj, "compiler", dict(MUJOCO_COMPILER, fusestatic=str(bool(fusestatic)).lower()))
    root.insert(0, mj)
    return ET.tostring(root, encoding="unicode") + "\n"


if __name__ == "__main__":
    import sys

    src, out_rs, out_mj = sys.argv[1:4]
    fixed = sys.argv[4].split(",") if len(sys.argv) > 4 and sys.argv[4] else []
    s = strip(open(src).read())
    open(out_rs, "w").write(s)
    open(out_mj, "w").write(for_mujoco(s, fixed))
