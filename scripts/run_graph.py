#!/usr/bin/env python3
"""
Run the whole node graph on a scenario (thin wrapper of rov_bringup.run_graph; options: --help).

.venv/bin/python scripts/run_graph.py --scenario paper      # or scripts/run_graph.sh
"""

from pathlib import Path
import sys

from rov_bringup.run_graph import main

if __name__ == '__main__':
    sys.exit(main(results=Path(__file__).resolve().parent.parent / 'results'))
