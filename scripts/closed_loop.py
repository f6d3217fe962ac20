#!/usr/bin/env python3
"""
Plant + controller + FDD chain in pure Python, one scenario.

A thin wrapper of rov_eval.closed_loop.

.venv/bin/python scripts/closed_loop.py --scenario paper --seed 0
"""

import sys

# the script's API, re-exported for callers that import it (hence the noqa)
from rov_eval.closed_loop import format_summary, main, noise_floor, run  # noqa: F401

if __name__ == '__main__':
    sys.exit(main())
