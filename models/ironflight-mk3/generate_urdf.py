#!/usr/bin/env python3
"""Writes ironflight_mk3.urdf, the project's own simplified iRonCub-Mk3 model.

Masses follow the public iRonCub-Mk3 figures (total ~66 kg, arm turbines
2.1 kg, jetpack 4.5 kg, chest turbines 2.5 kg); geometry is a simplified iCub
(x forward, y left, z up at the zero configuration). Inertias come from
box/cylinder/sphere formulas so they are physically consistent.
Run:  python3 models/ironflight-mk3/generate_urdf.py  (writes next to itself)
"""
import math
import os

PI = math.pi
DEG = PI / 180.0
CANT = 15.0 * DEG  # chest turbines canted outwards


def box(m, x, y, z):
    return (m / 12.0 * (y * y + z * z), m / 12.0 * (x * x + z * z), m / 12.0 * (x * x + y * y))


def cyl_z(m, r, length):
    i = m * (3.0 * r * r + length * length) / 12.0
    return (i, i, 0.5 * m * r * r)


def sphere(m, r):
    i = 0.4 * m * r * r
    return (i, i, i)


links = []
joints = []


def link(name, mass=None, com=(0, 0, 0), inertia=None, comment=None):
    if mass is None:
        links.append(f'  <link name="{name}"/>')
        return
    ixx, iyy, izz = inertia
    text = []
    if comment:
        text.append(f"  <!-- {comment} -->")
    text.append(f'  <link name="{name}">')
    text.append("    <inertial>")
    text.append(f'      <origin xyz="{com[0]:.4f} {com[1]:.4f} {com[2]:.4f}" rpy="0 0 0"/>')
    text.append(f'      <mass value="{mass:.3f}"/>')
    text.append(f'      <inertia ixx="{ixx:.6g}" ixy="0" ixz="0" iyy="{iyy:.6g}" iyz="0" izz="{izz:.6g}"/>')
    text.append("    </inertial>")
    text.append("  </link>")
    links.append("\n".join(text))


def joint(name, kind, parent, child, xyz, rpy=(0, 0, 0), axis=None, limit=None):
    text = [f'  <joint name="{name}" type="{kind}">']
    text.append(f'    <origin xyz="{xyz[0]:.4f} {xyz[1]:.4f} {xyz[2]:.4f}" '
                f'rpy="{rpy[0]:.10f} {rpy[1]:.10f} {rpy[2]:.10f}"/>')
    text.append(f'    <parent link="{parent}"/>')
    text.append(f'    <child link="{child}"/>')
    if axis is not None:
        text.append(f'    <axis xyz="{axis[0]} {axis[1]} {axis[2]}"/>')
    if limit is not None:
        lo, hi, effort, vel = limit
        text.append(f'    <limit lower="{lo * DEG:.6f}" upper="{hi * DEG:.6f}" effort="{effort}" velocity="{vel}"/>')
    text.append("  </joint>")
    joints.append("\n".join(text))


# --- pelvis and legs (leg joints fixed: the flight controller does not move them) ---
link("root_link", 2.66, (0, 0, 0), box(2.66, 0.10, 0.20, 0.10), "pelvis")
link("root_link_imu")
joint("root_link_imu_fixed_joint", "fixed", "root_link", "root_link_imu", (0.0, 0.0, 0.02))

for side, s in (("l", 1.0), ("r", -1.0)):
    link(f"{side}_hip", 2.24, (0, 0, -0.03), box(2.24, 0.10, 0.08, 0.08))
    joint(f"{side}_hip_pitch", "fixed", "root_link", f"{side}_hip", (0.0, s * 0.07, -0.03))
    link(f"{side}_upper_leg", 5.06, (0, 0, -0.10), cyl_z(5.06, 0.055, 0.20),
         "thigh: hip roll/yaw motors and upper leg")
    joint(f"{side}_hip_roll", "fixed", f"{side}_hip", f"{side}_upper_leg", (0.0, 0.0, -0.07))
    link(f"{side}_lower_leg", 5.23, (0, 0, -0.11), cyl_z(5.23, 0.05, 0.256))
    joint(f"{side}_knee", "fixed", f"{side}_upper_leg", f"{side}_lower_leg", (0.0, 0.0, -0.18))
    link(f"{side}_foot", 2.18, (0.03, 0, -0.06), box(2.18, 0.20, 0.09, 0.08), "ankle and foot")
    joint(f"{side}_ankle_pitch", "fixed", f"{side}_lower_leg", f"{side}_foot", (0.0, 0.0, -0.256))
    link(f"{side}_sole")
    joint(f"{side}_sole_fixed_joint", "fixed", f"{side}_foot", f"{side}_sole", (0.04, 0.0, -0.10))

# --- torso, chest, head ---
link("torso", 2.55, (0, 0, 0.07), box(2.55, 0.14, 0.20, 0.14), "waist (torso roll/pitch motors)")
joint("torso_roll", "fixed", "root_link", "torso", (0.0, 0.0, 0.06))
link("chest", 7.35, (0, 0, 0.13), box(7.35, 0.20, 0.30, 0.26))
joint("torso_yaw", "fixed", "torso", "chest", (0.0, 0.0, 0.14))
link("neck", 0.68, (0, 0, 0.04), cyl_z(0.68, 0.03, 0.08))
joint("neck_pitch", "fixed", "chest", "neck", (0.0, 0.0, 0.28))
link("head", 1.49, (0, 0, 0.08), sphere(1.49, 0.09))
joint("neck_yaw", "fixed", "neck", "head", (0.0, 0.0, 0.08))
link("head_tracking_camera")
joint("head_tracking_camera_fixed_joint", "fixed", "head", "head_tracking_camera", (0.09, 0.0, 0.08))

# --- jetpack: frame behind the chest and two turbines canted 15 deg outwards ---
link("chest_jetpack", 4.53, (0, 0, 0), box(4.53, 0.10, 0.34, 0.30), "jetpack frame, fuel lines, ECUs")
joint("jetpack", "fixed", "chest", "chest_jetpack", (-0.13, 0.0, 0.12))
link("tether_eyelet")
joint("tether_eyelet_fixed_joint", "fixed", "chest_jetpack", "tether_eyelet", (0.0, 0.0, 0.40))

# Jet frames: origin at the nozzle exit, +z along the exhaust; thrust on the
# robot acts along -z. FT frames: at the mount, same orientation as the jet.
TURBINE_LENGTH = 0.30
turbine_inertia_chest = cyl_z(2.485, 0.055, TURBINE_LENGTH)
turbine_inertia_arm = cyl_z(2.115, 0.05, TURBINE_LENGTH)
for side, s in (("l", 1.0), ("r", -1.0)):
    roll = PI + s * CANT  # exhaust = (0, s sin15, -cos15): down and outwards
    link(f"chest_{side}_jet_ft")
    joint(f"chest_{side}_jet_mount", "fixed", "chest_jetpack", f"chest_{side}_jet_ft",
          (0.0, s * 0.12, 0.05), (roll, 0.0, 0.0))
    link(f"chest_{side}_jet_turbine", 2.485, (0, 0, -TURBINE_LENGTH / 2), turbine_inertia_chest,
         "JetCat P250 turbine; frame at the nozzle, z along the exhaust")
    joint(f"{side}_jet_ft_sensor", "fixed", f"chest_{side}_jet_ft", f"chest_{side}_jet_turbine",
          (0.0, 0.0, TURBINE_LENGTH))

# --- arms: 4 joints, forearm with the turbine fixed below the elbow ---
for side, s in (("l", 1.0), ("r", -1.0)):
    link(f"{side}_shoulder_1", 0.81, (0, s * 0.02, 0), box(0.81, 0.06, 0.06, 0.06))
    joint(f"{side}_shoulder_pitch", "revolute", "chest", f"{side}_shoulder_1", (0.0, s * 0.13, 0.22),
          axis=(0, 1, 0), limit=(-95.0, 10.0, 40, 3.0))
    link(f"{side}_shoulder_2", 0.71, (0, s * 0.01, -0.02), box(0.71, 0.06, 0.06, 0.06))
    joint(f"{side}_shoulder_roll", "revolute", f"{side}_shoulder_1", f"{side}_shoulder_2",
          (0.0, s * 0.04, 0.0), axis=(s, 0, 0), limit=(0.0, 160.8, 40, 3.0))
    link(f"{side}_upper_arm", 1.68, (0, 0, -0.08), cyl_z(1.68, 0.04, 0.155))
    joint(f"{side}_shoulder_yaw", "revolute", f"{side}_shoulder_2", f"{side}_upper_arm",
          (0.0, 0.0, -0.03), axis=(0, 0, -s), limit=(-37.0, 80.0, 20, 3.0))
    link(f"{side}_forearm", 0.83, (0, 0, -0.05), cyl_z(0.83, 0.035, 0.10))
    joint(f"{side}_elbow", "revolute", f"{side}_upper_arm", f"{side}_forearm", (0.01, 0.0, -0.155),
          axis=(0, -1, 0), limit=(5.5, 106.0, 20, 3.0))
    link(f"{side}_arm_jet_ft")
    joint(f"{side}_arm_jet_mount", "fixed", f"{side}_forearm", f"{side}_arm_jet_ft",
          (0.075, 0.0, -0.05), (PI, 0.0, 0.0))  # alongside, in front of the forearm
    link(f"{side}_arm_jet_turbine", 2.115, (0, 0, -TURBINE_LENGTH / 2), turbine_inertia_arm,
         "JetCat P250 turbine; frame at the nozzle, z along the exhaust")
    joint(f"{side}_elbow_turbine", "fixed", f"{side}_arm_jet_ft", f"{side}_arm_jet_turbine",
          (0.0, 0.0, TURBINE_LENGTH))

header = """<?xml version="1.0"?>
<!-- ironflight-mk3: the ironflight project's own simplified iRonCub-Mk3 model.
     Generated by generate_urdf.py (edit that, not this file).
     Frames: x forward, y left, z up at the zero configuration.
     Jet frames (l_arm_jet_turbine, r_arm_jet_turbine, chest_l_jet_turbine,
     chest_r_jet_turbine): origin at the nozzle exit, +z along the exhaust;
     the thrust force on the robot acts along -z of the jet frame.
     FT frames *_jet_ft sit between each turbine and its mount. -->
<robot name="ironflight_mk3">"""

out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "ironflight_mk3.urdf")
with open(out, "w") as f:
    f.write(header + "\n" + "\n".join(links) + "\n" + "\n".join(joints) + "\n</robot>\n")
total = 0.0
for l in links:
    if "<mass" in l:
        total += float(l.split('mass value="')[1].split('"')[0])
print(f"wrote {out}: {len(links)} links, {len(joints)} joints, total mass {total:.3f} kg")
