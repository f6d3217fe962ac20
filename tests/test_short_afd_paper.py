"""The paper scenario in the shorter AFD configuration (config/fdd_short_afd.yaml)."""

import json
from pathlib import Path

import numpy as np
import pytest
from rov_fdd.config import DEFAULT_FDD_FILE, load_fdd_params

STORED_SUMMARY = Path(__file__).parent / 'data' / 'paper_summary.json'
SHORT = {
    **load_fdd_params(DEFAULT_FDD_FILE),
    **load_fdd_params(DEFAULT_FDD_FILE.with_name('fdd_short_afd.yaml')),
}


@pytest.mark.slow
def test_the_paper_scenario_in_the_short_configuration_same_decisions_shorter_phases():
    from rov_eval.closed_loop import run

    paper = json.loads(STORED_SUMMARY.read_text())
    short = run('paper', 0, SHORT)
    decisions = [(p['decision'], p['isolated_thruster']) for p in short['afd_phases']]
    assert decisions == [(p['decision'], p['isolated_thruster']) for p in paper['afd_phases']]
    np.testing.assert_allclose(short['w_hat_final'], paper['w_hat_final'], atol=0.02)
    for p, s in zip(paper['afd_phases'], short['afd_phases']):
        assert s['t_end'] - s['t_detect'] < p['t_end'] - p['t_detect'] - 2.0

