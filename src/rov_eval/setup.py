"""ament_python package rov_eval; also installs with plain `pip install -e`."""

from glob import glob

from setuptools import find_packages, setup

package_name = 'rov_eval'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={package_name: ['config/*.yaml', 'config/calibration/*.yaml']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob(package_name + '/config/*.yaml')),
        (
            'share/' + package_name + '/config/calibration',
            glob(package_name + '/config/calibration/*.yaml'),
        ),
    ],
    install_requires=[
        'setuptools',
        'numpy',
        'pyyaml',
        'tqdm',
        'dask',
        'distributed',
        'ros_param_file',
        'rov_model',
        'rov_msgs_py',
        'rov_scenario',
        'rov_sim',
        'rov_control',
        'rov_fdd',
        'rov_bringup',
    ],
    # colcon test runs test/ with pytest when pytest is a test dependency
    extras_require={'test': ['pytest']},
    zip_safe=True,
    maintainer='ROV AFTC maintainers',
    maintainer_email='maintainers@rov-aftc.example',
    description=(
        'Evaluation without middleware: the pure-Python closed loop (plant + controller + FDD), '
        'the Monte Carlo diagnosis campaign (local worker processes or a Dask cluster) with its '
        'scoring and report, and the FDD calibration.'
    ),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'closed_loop = rov_eval.closed_loop:main',
            'campaign = rov_eval.campaign:main',
            'calibrate = rov_eval.calibration:main',
            'campaign_compare = rov_eval.compare:main',
        ],
    },
)
