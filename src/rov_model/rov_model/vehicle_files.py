"""
The vehicle profiles: the bundled parameter files (vehicle.* and thrusters.*) and their names.

No middleware.
"""

from __future__ import annotations

from pathlib import Path

DEFAULT_VEHICLE_FILE = Path(__file__).with_name('config') / 'vehicle.yaml'

VEHICLE_PROFILES = {
    'paper': DEFAULT_VEHICLE_FILE,
    'bluerov2_heavy': DEFAULT_VEHICLE_FILE.with_name('bluerov2_heavy.yaml'),
    'ardusub_sitl': DEFAULT_VEHICLE_FILE.with_name('ardusub_sitl.yaml'),
}
"""The bundled vehicle profiles (run_graph --vehicle NAME): each a ROS 2 parameter file with
vehicle.* and thrusters.*; `paper` (the default) is the chosen vehicle of Table 1,
`ardusub_sitl` ArduSub SITL's vehicle (an approximation of its model, see the file)."""


def vehicle_file(name_or_path: str | Path) -> Path:
    """
    Return the parameter file of a bundled profile (VEHICLE_PROFILES) or of a YAML path.

    A name without a folder or a .yaml/.yml ending must be a bundled profile (ValueError). The
    file is not read here: ModelParameters.from_yaml and ThrusterParameters.from_yaml check it.
    """
    text = str(name_or_path)
    path = Path(text)
    if text.endswith(('.yaml', '.yml')) or path.parent != Path('.'):
        return path
    if text not in VEHICLE_PROFILES:
        raise ValueError(
            f"vehicle '{text}': no such bundled profile; expected one of "
            + ', '.join(VEHICLE_PROFILES)
            + ' or a path to a YAML file'
        )
    return VEHICLE_PROFILES[text]


def bundled_profile_name(vehicle: str | Path | None) -> str | None:
    """Return the name of the bundled profile `vehicle` is (a name or its file), else None."""
    if vehicle is None:
        return None
    text = str(vehicle)
    if text in VEHICLE_PROFILES:
        return text
    path = Path(text).resolve()
    return next((n for n, p in VEHICLE_PROFILES.items() if p.resolve() == path), None)
