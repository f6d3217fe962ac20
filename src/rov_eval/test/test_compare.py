"""Two campaigns side by side (rov_eval.compare): tables, differing verdicts, clear refusals."""

import json

import pytest
from rov_eval import campaign, compare


@pytest.fixture(scope='module')
def small_campaign(tmp_path_factory):
    """Run a 2-scenario campaign (a single fault and a disturbance, 40 s each)."""
    out = tmp_path_factory.mktemp('campaign')
    args = ['--runs', '2', '--seed', '2', '--workers', '1', '--duration', '40', '--out']
    args += [str(out), '--no-progress', '--categories', 'single,disturbance']
    assert campaign.main(args) == 0
    return out / 'campaign.json'


def test_a_campaign_beside_itself_has_equal_columns_and_no_differing_verdict(small_campaign):
    data = compare.load(small_campaign)
    text = compare.markdown(data, data, ('paper', 'cusum'))
    for cat in ('single', 'disturbance', 'overall'):
        assert f'## {cat}' in text
    rows = [line for line in text.splitlines() if line.startswith('| correct |')]
    assert len(rows) == 3
    for row in rows:
        cells = [c.strip() for c in row.strip('|').split('|')]
        assert cells[1] == cells[2]
    assert '## Runs whose verdict differs (0)' in text


def test_a_run_whose_verdict_changed_is_listed_with_both_verdicts(small_campaign):
    a = compare.load(small_campaign)
    b = json.loads(json.dumps(a))
    b['runs'][0]['correct'] = not a['runs'][0]['correct']
    b['runs'][0]['reason'] = 'made up for the test'
    text = compare.markdown(a, b, ('A', 'B'))
    assert '## Runs whose verdict differs (1)' in text
    assert f'| {a["runs"][0]["id"]} |' in text and 'made up for the test' in text


def test_campaigns_of_other_scenarios_are_refused(small_campaign, tmp_path, capsys):
    a = compare.load(small_campaign)
    b = json.loads(json.dumps(a))
    b['runs'] = b['runs'][:1]
    with pytest.raises(compare.CampaignMismatch):
        compare.markdown(a, b, ('A', 'B'))
    other = tmp_path / 'other.json'
    other.write_text(json.dumps(b))
    assert compare.main([str(small_campaign), str(other)]) == 2
    assert 'other scenarios' in capsys.readouterr().err


def test_a_file_that_is_not_a_campaign_gives_one_line_and_exit_2(small_campaign, tmp_path, capsys):
    bad = tmp_path / 'bad.json'
    bad.write_text('{"meta": {}}')
    assert compare.main([str(small_campaign), str(bad)]) == 2
    assert compare.main([str(small_campaign), str(tmp_path / 'missing.json')]) == 2
    assert compare.main([str(small_campaign), str(small_campaign), '--labels', 'one']) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 3 and all(line.startswith('campaign_compare:') for line in err)


def test_the_report_is_written_to_a_file(small_campaign, tmp_path):
    out = tmp_path / 'compare.md'
    assert compare.main([str(small_campaign), str(small_campaign), '--out', str(out)]) == 0
    assert out.read_text().startswith('# Two campaigns side by side: A | B')
