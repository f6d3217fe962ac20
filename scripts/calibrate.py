#!/usr/bin/env python3
"""
Calibrate the vehicle-dependent FDD numbers on a vehicle profile and write a parameter file.

A thin wrapper of rov_eval.calibration.

.venv/bin/python scripts/calibrate.py --vehicle bluerov2_heavy --seed 0 --out fdd_bluerov2.yaml
"""

import sys

from rov_eval.calibration import main

if __name__ == '__main__':
    sys.exit(main())
