#!/usr/bin/env python3
"""Plant + controller + FDD chain in pure Python, one scenario (thin wrapper of rov_bringup.closed_loop).

    .venv/bin/python scripts/closed_loop.py --scenario paper --seed 0
"""
import sys

from rov_bringup.closed_loop import format_summary, main, noise_floor, run  # noqa: F401  (the script's API)

if __name__ == '__main__':
    sys.exit(main())
