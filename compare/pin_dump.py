"""Writes the Pinocchio model of a URDF (optionally on a free-flyer root) as the plain text that
compare/pin_robot.cpp reads: "nq nv", then one line per joint with its kind (R, P, F), parent, axis (3),
placement rotation (9, rows) and translation (3), mass, lever (3) and inertia (xx xy yy xz yz zz).
Usage: python compare/pin_dump.py <file.urdf> [free] > model.txt"""
import sys

import numpy as np
import pinocchio as pin

free = len(sys.argv) > 2 and sys.argv[2] == "free"
model = pin.buildModelFromUrdf(sys.argv[1], pin.JointModelFreeFlyer()) if free else pin.buildModelFromUrdf(sys.argv[1])
print(model.nq, model.nv)
for i in range(1, model.njoints):
    joint = model.joints[i]
    name = joint.shortname()
    if name == "JointModelFreeFlyer":
        kind, axis = "F", [0.0, 0.0, 0.0]
    elif name.startswith(("JointModelR", "JointModelP")):
        kind = "R" if name.startswith("JointModelR") else "P"
        if name[-1] in "XYZ":
            axis = [0.0, 0.0, 0.0]
            axis["XYZ".index(name[-1])] = 1.0
        else:
            axis = list(np.asarray(joint.extract().axis).reshape(-1))
    else:
        raise SystemExit(f"joint {i} is a {name}, which pin_robot.cpp does not build")
    place, inertia = model.jointPlacements[i], model.inertias[i]
    I = inertia.inertia
    values = [kind, int(model.parents[i])] + axis + list(place.rotation.reshape(-1)) + list(place.translation)
    values += [inertia.mass] + list(inertia.lever) + [I[0, 0], I[0, 1], I[1, 1], I[0, 2], I[1, 2], I[2, 2]]
    print(" ".join(v if isinstance(v, str) else str(v) if isinstance(v, int) else repr(float(v)) for v in values))
