#!/usr/bin/env python3
"""
Monte Carlo diagnosis campaign (thin wrapper of rov_bringup.campaign; options: --help).

.venv/bin/python scripts/campaign.py --runs 200 --seed 1 --workers 2
"""

import sys

from rov_bringup.campaign import main

if __name__ == '__main__':
    sys.exit(main())
