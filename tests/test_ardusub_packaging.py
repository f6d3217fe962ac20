"""
The ArduSub driver's pymavlink: declared where it is used, at the version the README measured.

rov_sim's package.xml names rosdep's key (rosdistro rosdep/python.yaml: python3-pymavlink-pip,
pip only), its setup.py pins the same version as requirements.txt, and that is the one installed.
"""

from importlib.metadata import version
from pathlib import Path
import re
import xml.etree.ElementTree as ET

ROOT = Path(__file__).resolve().parents[1]


def pinned(text: str) -> str:
    (pin,) = re.findall(r'pymavlink==([0-9.]+)', text)
    return pin


def test_pymavlink_is_an_exec_depend_of_rov_driver_and_pinned_alike_everywhere():
    package = ET.parse(ROOT / 'src' / 'rov_driver' / 'package.xml').getroot()
    assert 'python3-pymavlink-pip' in [e.text for e in package.iter('exec_depend')]
    requirement = pinned((ROOT / 'requirements.txt').read_text())
    assert requirement == '2.4.50'
    assert pinned((ROOT / 'src' / 'rov_driver' / 'setup.py').read_text()) == requirement
    assert version('pymavlink') == requirement
