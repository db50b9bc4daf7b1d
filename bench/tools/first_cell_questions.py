#!/usr/bin/env python3
"""Questions that a strong first-cell contraction decides at once.

The seed circle (robots/seed_gough.ivm, joint tolerances +-1e-4 m) with one leg
bounded `margin` above its true largest length, with and without the control
errors +-1e-5 m: a safe question whose only difficulty is that the bound sits
just above the true maximum.  The true maximum comes from
bench/tools/reference_extremes.py (exact over the tolerance box at each instant,
golden-section refined in time).  Writes one spec file per question into DIR and
prints its name with the bound.

Usage:  python3 bench/tools/first_cell_questions.py DIR
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import reference_extremes as ref  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
ROBOTS = os.path.normpath(os.path.join(HERE, "..", "..", "robots"))


def spec(leg, bound, errors):
    if errors:
        err = "uncertain\n  dx = 0 +- 1e-5 unit \"m\";  dy = 0 +- 1e-5 unit \"m\";  dz = 0 +- 1e-5 unit \"m\";\n"
    else:
        err = "constants\n  dx = 0 unit \"m\";  dy = 0 unit \"m\";  dz = 0 unit \"m\";\n"
    return f"""# The seed circle, leg {leg} bounded just above its true largest length
# (bench/tools/first_cell_questions.py).  EXPECTED VERDICT: safe.
constants
  Rc = 0.1 unit "m";  zc = 0.7 unit "m";
  psi = 0 unit "rad";  theta = 0 unit "rad";  phi = 0 unit "rad";
{err}
time T in [0, 1];

let
  px = Rc*cos(2*pi*T) + dx;
  py = Rc*sin(2*pi*T) + dy;
  pz = zc + dz;

include "{ROBOTS}/seed_gough_geometry.ivm";
constants
  tol_joint = 1e-4 unit "m";
include "{ROBOTS}/gough_kinematics.ivm";
constraints
  leg{leg}: rho{leg} <= {bound!r} unit "m";
end
"""


def main():
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    for errors in (True, False):
        ref.CASES["q"] = ("seed_gough", ref.seed_circle, 1e-5 if errors else 0.0, 1e-4)
        legs = ref.extremes("q")
        for leg in range(1, 7):
            top = legs[leg - 1]["max"][0]
            for margin in (1e-3, 1e-6):
                name = f"leg{leg}_{'errors' if errors else 'exact'}_{margin:g}.ivm"
                with open(os.path.join(out, name), "w") as f:
                    f.write(spec(leg, top + margin, errors))
                print(name, repr(top + margin))


if __name__ == "__main__":
    main()
