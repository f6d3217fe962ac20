#!/usr/bin/env python3
"""
Monte Carlo diagnosis campaign (thin wrapper of rov_eval.campaign; options: --help).

.venv/bin/python scripts/campaign.py --runs 200 --seed 1 --workers 2
"""

import sys

from rov_eval.campaign import main

if __name__ == '__main__':
    sys.exit(main())
